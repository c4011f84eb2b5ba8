// Parameters that sit on a bound of their model: a fit whose optimum presses against a bound
// ("g5 = g6 = g7 = 5: on the upper bound of [-5, 5]") may want wider bounds, or a model without
// that freedom. `synergy fit` prints these warnings, and `synergy sweep`'s report lists them.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/archive/archive_layout.hpp>

namespace synergy::study {

/// A parameter is on a bound when it is within this fraction of its range's width of it.
inline constexpr double kBoundRelativeTolerance = 1e-3;

/// One line per bound that parameters sit on, in parameter order: "NAME[ = NAME…] = VALUE: on the
/// upper bound of [LO, HI]" (VALUE is the bound; parameters of the same bound joined). Empty when
/// none is. Sizes of `names`, `x`, `lower` and `upper` must agree (else std::invalid_argument).
std::vector<std::string> bound_warnings(const std::vector<std::string>& names, const Eigen::VectorXd& x,
                                        const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                        double relative_tolerance = kBoundRelativeTolerance);

/// bound_warnings for the successful fits among `runs` whose model is registered here (the
/// bounds and names come from it), each line prefixed "report: RUN_ID: "; at most `max_lines`
/// lines, then one that counts the rest.
std::vector<std::string> run_bound_warnings(const std::vector<archive::RunSummary>& runs, std::size_t max_lines = 20);

}  // namespace synergy::study
