// Loading of the tool's plug-ins: apps/plugins.hpp.
#include "apps/plugins.hpp"

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string_view>
#include <system_error>

#include <dlfcn.h>

#include "apps/cli_common.hpp"
#include <synergy/core/plugin.hpp>
#include <synergy/core/registry.hpp>

namespace synergy::cli {
namespace {

namespace fs = std::filesystem;

/// The libraries loaded so far (dlopen handles), so one named twice registers once.
std::vector<void*>& loaded_handles() {
  static std::vector<void*> handles;
  return handles;
}

std::string dl_error() {
  const char* e = ::dlerror();
  return e ? e : "unknown dlopen error";
}

}  // namespace

std::vector<PluginRequest> take_plugin_requests(std::vector<char*>& args, const char* env) {
  std::vector<PluginRequest> requests;
  if (env) {
    const std::string_view list(env);
    std::size_t begin = 0;
    while (begin <= list.size()) {
      const std::size_t end = std::min(list.find(':', begin), list.size());
      if (end > begin) requests.push_back({std::string(list.substr(begin, end - begin)), "SYNERGY_PLUGINS"});
      begin = end + 1;
    }
  }
  std::size_t i = 1;
  while (i < args.size()) {
    const std::string_view a(args[i]);
    std::string path;
    std::size_t taken = 1;
    if (a == "--plugin") {
      if (i + 1 >= args.size() || std::string_view(args[i + 1]).empty())
        throw UsageError("--plugin: needs a library path (synergy --plugin LIB.so COMMAND …)");
      path = args[i + 1];
      taken = 2;
    } else if (a.starts_with("--plugin=")) {
      path = std::string(a.substr(std::strlen("--plugin=")));
      if (path.empty()) throw UsageError("--plugin=: needs a library path (synergy --plugin LIB.so COMMAND …)");
    } else {
      break;
    }
    requests.push_back({path, "--plugin"});
    args.erase(args.begin() + static_cast<std::ptrdiff_t>(i), args.begin() + static_cast<std::ptrdiff_t>(i + taken));
  }
  return requests;
}

void load_plugin(const PluginRequest& request) {
  const std::string where = request.origin + ": plug-in " + request.path;
  std::error_code ec;
  const fs::file_status status = fs::status(request.path, ec);
  if (!fs::exists(status)) throw UsageError(where + ": no such file");
  if (!fs::is_regular_file(status)) throw UsageError(where + ": not a regular file");
  // A path without a slash would make dlopen search the library path instead of this file.
  const std::string file = fs::absolute(request.path, ec).string();
  ::dlerror();
  // RTLD_NOW: a symbol the tool does not export fails here, with its name, not at first use.
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw UsageError(where + ": cannot load it: " + dl_error());
  std::vector<void*>& handles = loaded_handles();
  if (std::find(handles.begin(), handles.end(), handle) != handles.end()) {
    ::dlclose(handle);  // drops the extra reference; the library stays loaded
    return;
  }
  using TextFunction = const char* (*)();
  using RegisterFunction = void (*)();
  auto* abi = reinterpret_cast<TextFunction>(::dlsym(handle, "synergy_plugin_abi"));
  if (!abi)
    throw UsageError(where +
                     ": not a synergy plug-in (it exports no synergy_plugin_abi; build it with "
                     "SYNERGY_PLUGIN(name) from <synergy/core/plugin.hpp>)");
  const char* tag = abi();
  if (!tag || std::strcmp(tag, SYNERGY_PLUGIN_ABI_TAG) != 0)
    throw UsageError(where + ": built for '" + (tag ? tag : "(null)") + "', but this synergy is '" +
                     SYNERGY_PLUGIN_ABI_TAG + "': rebuild the plug-in against this synergy's headers");
  auto* entry = reinterpret_cast<RegisterFunction>(::dlsym(handle, "synergy_plugin_register"));
  if (!entry) throw UsageError(where + ": a synergy plug-in without its entry function synergy_plugin_register");
  // Registered before it runs: a failed registration ends the command anyway, and a library
  // whose registration half ran must not run again.
  handles.push_back(handle);
  try {
    const RefuseReplacedNames no_replacing;  // a name another plug-in registered is refused
    entry();
  } catch (const std::exception& e) {
    throw UsageError(where + ": " + e.what());
  } catch (...) {
    throw UsageError(where + ": its registration threw something that is not a std::exception");
  }
}

}  // namespace synergy::cli
