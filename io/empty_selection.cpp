#include <synergy/io/empty_selection.hpp>

#include <algorithm>
#include <set>

namespace synergy::io {
namespace {

std::string tag(const Motion& m, const char* key) {
  const auto it = m.tags.find(key);
  return it == m.tags.end() ? std::string() : it->second;
}

template <class T>
std::vector<std::string> texts(const std::vector<T>& v) {
  std::vector<std::string> out;
  for (const T& x : v) {
    if constexpr (std::is_same_v<T, std::string>) out.push_back(x);
    else out.push_back(std::to_string(x));
  }
  return out;
}

/// One selection key: its names, its values, what a motion has for it, and how to clear it.
struct Key {
  const char* name;
  const char* noun;
  std::vector<std::string> asked;
  std::string (*value)(const SourceMotion&);
};

/// Numbers sort as numbers ("2" before "10"), words as words.
bool value_less(const std::string& a, const std::string& b) {
  const bool na = !a.empty() && a.find_first_not_of("0123456789") == std::string::npos;
  const bool nb = !b.empty() && b.find_first_not_of("0123456789") == std::string::npos;
  if (na && nb) return a.size() != b.size() ? a.size() < b.size() : a < b;
  if (na != nb) return na;
  return a < b;
}

}  // namespace

std::optional<EmptySelection> explain_empty_selection(const std::string& format, const SourceRequest& request) {
  const MotionSelection& s = request.select;
  const std::vector<Key> keys = {
      {"subjects", "subject", s.subjects, [](const SourceMotion& m) { return m.subject; }},
      {"tasks", "task", texts(s.tasks), [](const SourceMotion& m) { return tag(m.motion, "task"); }},
      {"repetitions", "repetition", texts(s.repetitions), [](const SourceMotion& m) { return tag(m.motion, "repetition"); }},
      {"motion_ids", "motion id", texts(s.motion_ids), [](const SourceMotion& m) { return tag(m.motion, "motion_id"); }},
      {"kinds", "kind", s.kinds, [](const SourceMotion& m) { return tag(m.motion, "kind"); }},
      {"targets", "target", s.targets, [](const SourceMotion& m) { return m.target; }},
  };
  // The request with the first `n` keys of the selection (no pairing, no limit).
  const auto partial = [&](std::size_t n) {
    SourceRequest r = request;
    r.select = MotionSelection{};
    r.select.segment = s.segment;
    if (n > 0) r.select.subjects = s.subjects;
    if (n > 1) r.select.tasks = s.tasks;
    if (n > 2) r.select.repetitions = s.repetitions;
    if (n > 3) r.select.motion_ids = s.motion_ids;
    if (n > 4) r.select.kinds = s.kinds;
    if (n > 5) r.select.targets = s.targets;
    return r;
  };
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (keys[k].asked.empty()) continue;
    // The default loader leaves `subjects` to the study: apply it here for every format.
    const auto load = [&](std::size_t n) {
      std::vector<SourceMotion> got = load_source_motions(format, partial(n));
      if (n > 0 && !s.subjects.empty())
        std::erase_if(got, [&](const SourceMotion& m) {
          return std::find(s.subjects.begin(), s.subjects.end(), m.subject) == s.subjects.end();
        });
      return got;
    };
    const std::vector<SourceMotion> before = load(k);
    if (before.empty()) return std::nullopt;  // an earlier key alone kept some: not this one
    std::set<std::string> present;
    for (const SourceMotion& m : before) present.insert(keys[k].value(m));
    const bool kept = std::any_of(keys[k].asked.begin(), keys[k].asked.end(),
                                  [&](const std::string& v) { return present.count(v) > 0; });
    if (kept) continue;
    EmptySelection e{keys[k].name, keys[k].noun, keys[k].asked, {present.begin(), present.end()}};
    std::sort(e.present.begin(), e.present.end(), value_less);
    return e;
  }
  return std::nullopt;
}

std::string empty_selection_message(const EmptySelection& e, const std::string& what) {
  constexpr std::size_t kShown = 20;
  std::string list;
  for (std::size_t i = 0; i < e.present.size() && i < kShown; ++i)
    list += (i ? ", " : "") + (e.present[i].empty() ? std::string("(none)") : e.present[i]);
  if (e.present.size() > kShown) list += ", … (" + std::to_string(e.present.size()) + " in all)";
  std::string plural = e.key;
  std::replace(plural.begin(), plural.end(), '_', ' ');
  return what + ": no motion has " + (e.asked.size() > 1 ? "any of these " + plural : "this " + e.noun) + "; " +
         plural + " present: " + (list.empty() ? "none" : list);
}

std::string study_spelling(const EmptySelection& e) {
  const bool quoted = e.key == "subjects" || e.key == "kinds" || e.key == "targets";
  std::string out = e.key + " = [";
  for (std::size_t i = 0; i < e.asked.size(); ++i)
    out += (i ? ", " : "") + (quoted ? "\"" + e.asked[i] + "\"" : e.asked[i]);
  return out + "]";
}

}  // namespace synergy::io
