// A thread-safe table of named factories: the mechanism behind the IK optimiser, synergy model and
// searcher registries (register_*, *_names, make_*), so that users add their own by name.
#pragma once

#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <synergy/core/errors.hpp>

namespace synergy {

template <typename Factory>
class FactoryRegistry {
 public:
  /// Adds `name`, or replaces it. `what` names the registering function in errors.
  void add(const std::string& name, Factory factory, const char* what) {
    if (name.empty()) throw InputError(std::string(what) + ": empty name");
    if constexpr (std::is_constructible_v<bool, const Factory&>)
      if (!factory) throw InputError(std::string(what) + ": '" + name + "': empty factory");
    std::lock_guard lock(mutex_);
    factories_[name] = std::move(factory);
  }

  /// Removes `name`; false when it was not registered.
  bool remove(const std::string& name) {
    std::lock_guard lock(mutex_);
    return factories_.erase(name) > 0;
  }

  /// The factory of `name`, or an empty one when there is none (a copy: it runs unlocked).
  Factory find(std::string_view name) const {
    std::lock_guard lock(mutex_);
    const auto it = factories_.find(name);
    return it == factories_.end() ? Factory{} : it->second;
  }

  /// The registered names, sorted.
  std::vector<std::string> names() const {
    std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    for (const auto& [name, _] : factories_) out.push_back(name);
    return out;
  }

  /// The registered names as "a, b, c" (for "unknown …" messages).
  std::string known() const {
    std::string out;
    for (const std::string& n : names()) out += (out.empty() ? "" : ", ") + n;
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Factory, std::less<>> factories_;
};

}  // namespace synergy
