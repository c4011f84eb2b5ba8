// Plug-ins for the stock `synergy` tool (docs/extending.md, "Plug-ins"): a shared library that
// registers models, IK optimisers, searchers, capture formats or sweep axes when the tool loads it
// (`synergy --plugin LIB.so …`, or SYNERGY_PLUGINS=LIB.so:LIB.so). One source file of the plug-in
// says
//
//   #include <synergy/core/plugin.hpp>
//   SYNERGY_PLUGIN("my_models") {
//     synergy::register_synergy_model("MyModel", [] { return std::make_unique<MyModel>(); });
//   }
//
// and the library is built against the headers of the synergy it is loaded into, linking no
// synergy library (CMake: target_link_libraries(LIB PRIVATE synergy::plugin) on a MODULE library):
// its synergy symbols resolve against the tool, which exports them, so what it registers lands in
// the tool's own registries. The macro defines three C functions the tool looks up:
//   synergy_plugin_abi()       the ABI tag below, as compiled into the plug-in; the tool refuses a
//                              library whose tag is not its own, naming both;
//   synergy_plugin_name()      the name given to the macro (for messages);
//   synergy_plugin_register()  the body after the macro: it registers, and may throw (a name
//                              already taken, a bad option description): the tool then refuses the
//                              library with the message.
// Register in the body only, not from static initialisers, which run inside dlopen where an error
// cannot be reported.
#pragma once

#include <string>  // the C++ library's ABI macros (_GLIBCXX_USE_CXX11_ABI, _LIBCPP_ABI_VERSION)

#include <Eigen/Core>

#include <synergy/build_info.hpp>

#define SYNERGY_PLUGIN_STRINGIFY_(x) #x
#define SYNERGY_PLUGIN_STRINGIFY(x) SYNERGY_PLUGIN_STRINGIFY_(x)

/// Raised when what a plug-in and the tool share changes in a way a version number would not show.
#define SYNERGY_PLUGIN_INTERFACE 1

#if defined(_GLIBCXX_USE_CXX11_ABI)
#define SYNERGY_PLUGIN_CXX_ABI_ "libstdc++ cxx11-abi " SYNERGY_PLUGIN_STRINGIFY(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_ABI_VERSION)
#define SYNERGY_PLUGIN_CXX_ABI_ "libc++ abi " SYNERGY_PLUGIN_STRINGIFY(_LIBCPP_ABI_VERSION)
#else
#define SYNERGY_PLUGIN_CXX_ABI_ "unknown C++ library"
#endif

/// What must be equal between the tool and a plug-in for the objects they pass each other (models,
/// searchers, Eigen vectors, std::string, exceptions) to mean the same thing: synergy's exact
/// version (its headers), the plug-in interface, Eigen's version and its allocator choice (a vector
/// allocated on one side is freed on the other), and the C++ library's ABI. A literal, so the
/// plug-in's copy is its own and not the tool's.
#define SYNERGY_PLUGIN_ABI_TAG                                                                           \
  "synergy " SYNERGY_VERSION_STRING ", plugin interface " SYNERGY_PLUGIN_STRINGIFY(SYNERGY_PLUGIN_INTERFACE) \
  ", Eigen " SYNERGY_PLUGIN_STRINGIFY(EIGEN_WORLD_VERSION) "." SYNERGY_PLUGIN_STRINGIFY(EIGEN_MAJOR_VERSION) "." \
  SYNERGY_PLUGIN_STRINGIFY(EIGEN_MINOR_VERSION) " malloc-aligned " SYNERGY_PLUGIN_STRINGIFY(EIGEN_MALLOC_ALREADY_ALIGNED) \
  ", " SYNERGY_PLUGIN_CXX_ABI_

#define SYNERGY_PLUGIN_EXPORT_ __attribute__((visibility("default")))

/// Defines the plug-in's entry points; the braces after it are the registration body.
#define SYNERGY_PLUGIN(NAME)                                                                      \
  static void synergy_plugin_register_body_();                                                  \
  extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_abi();                           \
  extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_name();                          \
  extern "C" SYNERGY_PLUGIN_EXPORT_ void synergy_plugin_register();                             \
  extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_abi() { return SYNERGY_PLUGIN_ABI_TAG; } \
  extern "C" SYNERGY_PLUGIN_EXPORT_ const char* synergy_plugin_name() { return NAME; }          \
  extern "C" SYNERGY_PLUGIN_EXPORT_ void synergy_plugin_register() { synergy_plugin_register_body_(); } \
  static void synergy_plugin_register_body_()
