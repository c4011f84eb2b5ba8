// Replay of an archived run: rebuilds the chain (from its stored arrays), the IK optimiser, the
// synergy model and the controller options from what a archive::RunRecord stores alone, re-synthesises each
// of its motions with core::synthesize_frames (free mode when frames ≤ 0) and compares the result
// with the stored motion. On the build that wrote the archive the two are bit-identical.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <synergy/core/motion.hpp>
#include <synergy/archive/run_record.hpp>

namespace synergy::study {

struct SynthesisReplay {
  std::string motion_id;
  int frames = 0;                ///< frames recomputed
  int stored_frames = 0;         ///< frames of the stored motion
  double max_position_diff = 0;  ///< max |x_replayed − x_stored| over frames, points, axes (m)
  double max_angle_diff = 0;     ///< same over Θ (rad); 0 when the stored motion has no angles
  bool bit_identical = false;    ///< every position and angle equal as doubles
  std::string stop_reason;       ///< of the replayed synthesis
  double stored_distance = 0;    ///< d(stored motion, captured) as archived (m)
  double distance = -1;          ///< d(replayed, captured) recomputed (m); −1 without the captured motion
};

struct ReplayResult {
  std::string run_id;
  std::vector<SynthesisReplay> syntheses;
  double max_position_diff = 0;  ///< over every synthesis (m); +inf when frame counts differ
  double max_angle_diff = 0;     ///< rad
  bool bit_identical = true;
  bool within(double tolerance_m) const { return max_position_diff <= tolerance_m; }
};

/// Synthesis `index` of `run` recomputed from the record alone. Throws InputError for
/// unknown model or optimiser names, bad options or inconsistent sizes.
Motion resynthesize(const archive::RunRecord& run, std::size_t index, SynthesisSummary* summary = nullptr);

/// Looks up a captured motion by id (nullptr when unavailable).
using CapturedLookup = std::function<const Motion*(const std::string& motion_id)>;

/// Recomputes every synthesis of `run` and compares it with the stored motion; with `captured`,
/// also recomputes the distance to the captured motion.
ReplayResult replay_run(const archive::RunRecord& run, const CapturedLookup& captured = {});

}  // namespace synergy::study
