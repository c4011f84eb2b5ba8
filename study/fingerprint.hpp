// Study fingerprints (docs/archive.md, "Fingerprints"): what every committed run records of what it
// was made from, so a resume never mixes runs made under other settings or from other captures.
// A run's fingerprint has two SHA-256 digests: of its study's run settings as its searcher sees
// them (run_settings_text: resolved, defaults written out, paths relative to the data root) and of
// the captures its training group read (the digests of the files' raw bytes, sorted; no paths, so
// moving the data is not a change). The archive's provenance lists every capture file the study
// read with its digest, so a resume over changed captures names the file that changed.
#pragma once

#include <string>
#include <vector>

#include <synergy/archive/run_record.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>

namespace synergy::study {

/// SHA-256 (hex) of run_settings_text(study, searcher).
std::string settings_fingerprint(const StudyConfig& study, const std::string& searcher);

/// SHA-256 (hex) of what the groups' motions were read from: one line per distinct capture file,
/// its digest, sorted; a motion given in memory contributes the digest of its samples instead.
std::string data_fingerprint(const std::vector<const TrainingGroup*>& groups);

/// The fingerprint of a run of `searcher` on `groups` (its training group; a transfer adds the
/// group it is scored on).
archive::Fingerprint run_fingerprint(const StudyConfig& study, const std::string& searcher,
                                     const std::vector<const TrainingGroup*>& groups);

/// Every capture file the groups' motions were read from, in first-reading order, each path
/// relative to the study's data root (absolute when outside it): Provenance::captures.
std::vector<io::FileDigest> study_captures(const StudyConfig& study, const std::vector<const TrainingGroup*>& groups);

/// Empty when no file the archive recorded changed; otherwise the first one that did, as
/// "FILE: changed since the archive's runs were made from it (SHA-256 a1b2… then, c3d4… now)".
/// Files read only on one side are not changes here (they change the runs' data fingerprints).
std::string capture_change(const std::vector<io::FileDigest>& recorded, const std::vector<io::FileDigest>& current);

}  // namespace synergy::study
