// A thread-safe table of named factories: the mechanism behind the IK optimiser, synergy model and
// searcher registries (register_*, *_names, make_*), so that users add their own by name.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <synergy/core/errors.hpp>

namespace synergy {

/// `text` with every character outside printable ASCII as \xNN, so that a message stays one line.
inline std::string printable_name(std::string_view text) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) out += c;
    else out += std::string("\\x") + hex[u >> 4] + hex[u & 15];
  }
  return out;
}

/// The rule of every user-registered name (models, IK optimisers, searchers, capture formats, sweep
/// axes): 1 to 64 letters, digits, '_', '-' or '+' — a run id's characters (archive ids) less its
/// '.', which separates a run id's parts — so that two names never make one run id; and no name a
/// built-in has (`builtin`). Throws InputError "WHAT: 'NAME': problem".
inline void check_registered_name(const char* what, std::string_view name, bool builtin) {
  const auto fail = [&](const std::string& why) {
    throw InputError(std::string(what) + ": '" + printable_name(name) + "': " + why);
  };
  if (name.empty()) throw InputError(std::string(what) + ": empty name");
  if (name.size() > 64) fail("longer than 64 characters");
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
          c == '+'))
      fail("a name holds letters, digits, _ - + only (it is part of run ids)");
  if (builtin) fail("a built-in name");
}

/// While one is alive, FactoryRegistry::add refuses a name that is already registered instead of
/// replacing it: the tool holds one while it loads plug-ins (apps/plugins.cpp), so two plug-ins
/// cannot take each other's names.
class RefuseReplacedNames {
 public:
  RefuseReplacedNames() { ++depth(); }
  ~RefuseReplacedNames() { --depth(); }
  RefuseReplacedNames(const RefuseReplacedNames&) = delete;
  RefuseReplacedNames& operator=(const RefuseReplacedNames&) = delete;
  static bool active() { return depth() > 0; }

 private:
  static std::atomic<int>& depth() {
    static std::atomic<int> d{0};
    return d;
  }
};

template <typename Factory>
class FactoryRegistry {
 public:
  /// Adds a user's `name`, or replaces a user's (refused under RefuseReplacedNames): the name
  /// follows check_registered_name and is no built-in's. `what` names the registering function in errors.
  void add(const std::string& name, Factory factory, const char* what) {
    bool builtin = false;
    {
      std::lock_guard lock(mutex_);
      builtin = builtins_.count(name) > 0;
    }
    check_registered_name(what, name, builtin);
    if constexpr (std::is_constructible_v<bool, const Factory&>)
      if (!factory) throw InputError(std::string(what) + ": '" + name + "': empty factory");
    std::lock_guard lock(mutex_);
    if (RefuseReplacedNames::active() && factories_.count(name))
      throw InputError(std::string(what) + ": '" + printable_name(name) + "': already registered (by another plug-in?)");
    factories_[name] = std::move(factory);
  }

  /// Adds one of the project's own entries, which a user registration may not replace.
  void add_builtin(const std::string& name, Factory factory) {
    std::lock_guard lock(mutex_);
    builtins_.insert(name);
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
  std::set<std::string, std::less<>> builtins_;
};

}  // namespace synergy
