// The bundled synthetic reaching set's file format (datasets/README.md; the generator is
// prep/synthetic_reaching.hpp): CSV, a comment line marking the data as synthetic, a comment line
// with the generator's parameters (rate_hz=… among them), the header, then one row per frame:
// subject, trial, target (1..12), phase (reach or return), frame, and x, y, z in metres (trunk
// frame) of the clavicle, shoulder, elbow, wrist and end effector.
#pragma once

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/core/task.hpp>

namespace synergy::io {

/// Writes trials (roles Clavicle, Shoulder, Elbow, Wrist, EndEffector; tags subject, trial and
/// target; the task [target, rest]) with 0.1 mm resolution; `parameters` is the second comment
/// line ("seed=1 … rate_hz=100 …").
void write_synthetic_reaching_csv(std::ostream& out, const std::vector<SegmentedMotion>& trials,
                                  std::string_view parameters);

/// Reads the CSV back: one SegmentedMotion per (subject, trial) with its task (the reach's last
/// hand position, then the return's, switching at the first "return" row). Rejects malformed input
/// with IoError "file:line: problem".
std::vector<SegmentedMotion> parse_synthetic_reaching_csv(std::string_view text, const std::string& source);
std::vector<SegmentedMotion> read_synthetic_reaching_csv(const std::string& path);

/// True when the text starts like this format (its comment line or header).
bool looks_like_synthetic_reaching(std::string_view text);

}  // namespace synergy::io
