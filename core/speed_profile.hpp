// The hand speed profile, defined once: the report's speed table, the figures (Fig. 5, through
// the series `synergy report --plots` writes), the viewer and any speed-aware objective all use
// it. v(f) = ‖x_ee(f+1) − x_ee(f−1)‖·rate/2 by central differences (one-sided at the first and last
// frame), in m/s, unfiltered (core end_effector_speed); time t(f) = f/rate in seconds since the
// motion's first frame. Its measures: the peak within a frame range and the Pearson correlation
// of two profiles over their common frames.
#pragma once

#include <Eigen/Core>

#include <synergy/core/motion.hpp>

namespace synergy {

/// The hand's speed at every frame, m/s.
Eigen::VectorXd hand_speed_profile(const Motion& motion);

/// The fastest frame of speed[first, last] (last < 0: to the end) and its time and speed.
struct SpeedPeak {
  int frame = 0;
  double time_s = 0.0;   ///< frame / rate_hz
  double speed = 0.0;    ///< m/s
};
SpeedPeak speed_peak(const Eigen::VectorXd& speed, double rate_hz, int first = 0, int last = -1);

/// Pearson correlation of a and b over their first min(|a|, |b|) frames; NaN when either is
/// constant there.
double speed_correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

}  // namespace synergy
