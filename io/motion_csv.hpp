// CSV export of a motion for spreadsheets and plotting: one row per frame,
//   frame,time_s,<role>_x,<role>_y,<role>_z …[,<dof>_rad …]
// positions in metres, angles in radians, numbers printed so they read back to the same double.
#pragma once

#include <ostream>
#include <string>

#include "core/motion.hpp"

namespace synergy::io {

void write_motion_csv(std::ostream& out, const Motion& motion);
/// Writes atomically (temporary file and rename). Throws IoError.
void write_motion_csv(const std::string& path, const Motion& motion);

}  // namespace synergy::io
