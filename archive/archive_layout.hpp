// The archive's layout (docs/archive.md) on open HDF5 groups: one run under /runs/<run-id>, one
// captured motion under /motions/<id>. The same functions write the per-run files of ARCHIVE.runs/
// and read the consolidated archive.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include <synergy/archive/hdf5.hpp>
#include <synergy/archive/run_record.hpp>

namespace synergy::archive {

/// The most frames a stored motion may declare (10^7: 28 hours at 100 Hz); a reader refuses a
/// larger positions dataset before reading it.
inline constexpr int kMaxStoredFrames = 10'000'000;
/// The frame rates a stored motion or synthesis may have (Hz); others are refused on reading.
inline constexpr double kMinRateHz = 0.1;
inline constexpr double kMaxRateHz = 100'000.0;

/// Writes /runs/<id> below `runs` (the "runs" group). Throws io::IoError when validate(run) fails.
void write_run(const h5::Group& runs, const RunRecord& run, const h5::DatasetOptions& options = {});
RunRecord read_run(const h5::Group& runs, const std::string& id);
void write_motion(const h5::Group& motions, const ReferenceMotion& motion, const h5::DatasetOptions& options = {});
ReferenceMotion read_motion(const h5::Group& motions, const std::string& id);

/// A run's cell, status and results without its history and syntheses (for listings, reports and
/// the later phases of a resumed sweep).
struct RunSummary {
  std::string run_id;
  CellCoordinates cell;
  RunStatus status = RunStatus::Ok;
  std::string message;
  std::string stop_reason;
  double best_distance = 0.0;
  double wall_time_s = 0.0;
  std::int64_t evaluations = 0;
  Eigen::VectorXd best_parameters;
  std::vector<std::string> parameter_names;  ///< the model's name of each best_parameters entry
  std::string host, cpu;  ///< where it was computed (empty in format 1)
  int rank = -1;          ///< MPI rank, −1 outside MPI
  std::string evaluation = "scalar";  ///< how the search evaluated ("scalar", "batched")
  std::string warm_start;  ///< run ids whose best parameters seeded the search, comma-separated
  double speed_weight = 0.0;  ///< w (s) of the speed-aware objective, 0 for the distance alone
  std::string source;  ///< file it was read from
};
RunSummary read_run_summary(const h5::Group& runs, const std::string& id);
/// The fingerprint attributes of /runs/<id> alone (empty for a run written before them).
Fingerprint read_run_fingerprint(const h5::Group& runs, const std::string& id);

}  // namespace synergy::archive
