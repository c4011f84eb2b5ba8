// Why a motion selection selects nothing: the first selection key after which no motion is left,
// with the values the motions have for that key ("--kind rech: no motion has this kind; kinds
// present: reach, return"). `synergy inspect`, `sweep` and `fit` say it where a selection is empty.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <synergy/io/capture_format.hpp>

namespace synergy::io {

struct EmptySelection {
  std::string key;                   ///< the study file's name: "subjects", "tasks", "kinds", …
  std::string noun;                  ///< one of them: "subject", "task", "kind", …
  std::vector<std::string> asked;    ///< the key's values in the selection
  std::vector<std::string> present;  ///< the values the motions the earlier keys kept have, sorted
};

/// Loads `request`'s source again with the selection's keys applied one at a time, in
/// MotionSelection's order (subjects, tasks, repetitions, motion_ids, kinds, targets), and returns
/// the first key that leaves no motion. nullopt when every key alone keeps some motion (the
/// combination or pair_with_return empties it) or the source holds no motion at all.
/// Throws what load_source_motions throws.
std::optional<EmptySelection> explain_empty_selection(const std::string& format, const SourceRequest& request);

/// "WHAT: no motion has this kind; kinds present: reach, return" (at most 20 values listed, then a
/// count); `what` names the key as the caller spells it ("--kind rech", "kinds = [\"rech\"]").
std::string empty_selection_message(const EmptySelection& e, const std::string& what);
/// The key and its values as a study file writes them: kinds = ["rech"].
std::string study_spelling(const EmptySelection& e);

}  // namespace synergy::io
