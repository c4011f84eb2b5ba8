// CSV export of a motion for spreadsheets and plotting, and its read-back: one row per frame,
//   frame,time_s,<role>_x,<role>_y,<role>_z …[,<dof>_rad …]
// positions in metres, angles in radians, numbers printed so they read back to the same double.
// read_motion_csv(write_motion_csv(m)) gives m back (name and tags apart; the rate is recovered
// from the time column).
#pragma once

#include <ostream>
#include <string>
#include <string_view>

#include <synergy/core/motion.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {

void write_motion_csv(std::ostream& out, const Motion& motion);
/// Writes atomically (io/text_file.hpp: write_text_file_atomic, `existing` as there). Throws IoError.
void write_motion_csv(const std::string& path, const Motion& motion, ExistingOutput existing = ExistingOutput::kReplace);

/// Parses the format above; `source` names the input in errors. Throws IoError "source:line: problem"
/// for a bad header, ragged rows, non-numeric or non-finite values, frame numbers out of order or a
/// time column that is not uniform. The motion is named after the source's file stem.
Motion parse_motion_csv(std::string_view text, const std::string& source);
/// Reads a file written by write_motion_csv. Throws IoError.
Motion read_motion_csv(const std::string& path);

}  // namespace synergy::io
