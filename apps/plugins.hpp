// Plug-ins of the synergy tool (docs/extending.md, "Plug-ins"): shared libraries named by
// `--plugin LIB` (before the subcommand, repeatable) or SYNERGY_PLUGINS (LIB:LIB), loaded before
// the command line is parsed, so what they register (models, IK optimisers, searchers, capture
// formats, sweep axes) is there for every subcommand. Nothing an archive or a study file says is
// ever loaded.
#pragma once

#include <string>
#include <vector>

namespace synergy::cli {

/// One library to load and where it was named ("--plugin" or "SYNERGY_PLUGINS").
struct PluginRequest {
  std::string path;
  std::string origin;
};

/// The libraries of SYNERGY_PLUGINS (`env`, colon-separated; empty entries, as in "a.so:" or an
/// empty variable, name nothing) then of the leading `--plugin LIB` / `--plugin=LIB` arguments,
/// which are removed from `args` (args[0] is the program). Throws UsageError for `--plugin`
/// without a library.
std::vector<PluginRequest> take_plugin_requests(std::vector<char*>& args, const char* env);

/// Loads one library and runs its registration (core/plugin.hpp). Throws UsageError naming the
/// library's path and where it was named when the file is missing, dlopen fails (with dlerror's
/// text), the library is not a synergy plug-in, its ABI tag is not this tool's (both tags named),
/// it has no entry function, or its registration throws (a name already taken). A library
/// already loaded (the same file named twice) is not registered again.
void load_plugin(const PluginRequest& request);

}  // namespace synergy::cli
