// Libraries the tool must refuse as plug-ins (plugin_cli_test.cpp), one per BAD_PLUGIN value:
//   1  a shared library that is not a synergy plug-in (no synergy_plugin_abi);
//   2  a plug-in built for another synergy: its ABI tag is not the tool's;
//   3  a plug-in tag without the entry function synergy_plugin_register.
#include <synergy/core/plugin.hpp>

#if BAD_PLUGIN == 1
extern "C" SYNERGY_PLUGIN_EXPORT_ int some_other_library_function();
extern "C" SYNERGY_PLUGIN_EXPORT_ int some_other_library_function() { return 42; }
#elif BAD_PLUGIN == 2
extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_abi();
extern "C" SYNERGY_PLUGIN_EXPORT_ void synergy_plugin_register();
extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_abi() { return "synergy 0.0.1, plugin interface 0"; }
extern "C" SYNERGY_PLUGIN_EXPORT_ void synergy_plugin_register() {}
#elif BAD_PLUGIN == 3
extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_abi();
extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_abi() { return SYNERGY_PLUGIN_ABI_TAG; }
#else
#error "BAD_PLUGIN must be 1, 2 or 3"
#endif
