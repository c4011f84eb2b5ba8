// Parameters on a bound (study/bounds.hpp): the lines `synergy fit` prints and reports list.
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <synergy/core/synergy_model.hpp>
#include <synergy/study/bounds.hpp>

namespace synergy::study {
namespace {

TEST(BoundWarnings, ParametersOnOneBoundAreJoinedAndTheToleranceIsRelative) {
  const std::vector<std::string> names = {"g1", "g5", "g6", "g7", "t0", "s"};
  Eigen::VectorXd lower(6), upper(6), x(6);
  lower << -5, -5, -5, -5, 0, 1;
  upper << 5, 5, 5, 5, 20, 10;
  // g5 exactly on 5, g6 within 0.1% of the range (0.01), g7 just outside it, t0 on 0, s inside.
  x << 0.3, 5.0, 4.995, 5.0, 0.0, 5.0;
  std::vector<std::string> w = bound_warnings(names, x, lower, upper);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], "g5 = g6 = g7 = 5: on the upper bound of [-5, 5]");
  EXPECT_EQ(w[1], "t0 = 0: on the lower bound of [0, 20]");
  x[3] = 4.98;  // 0.2% of the width below the bound: not on it
  w = bound_warnings(names, x, lower, upper);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], "g5 = g6 = 5: on the upper bound of [-5, 5]");
  x << 0.3, 1.0, -2.0, 0.0, 10.0, 5.0;
  EXPECT_TRUE(bound_warnings(names, x, lower, upper).empty());
  EXPECT_THROW(bound_warnings({"a"}, x, lower, upper), std::invalid_argument);
}

TEST(BoundWarnings, ReportLinesComeFromTheRunsModelAndSkipFailuresAndUnknownModels) {
  const auto model = make_synergy_model("SC");
  const int dofs = 7;
  Eigen::VectorXd lower, upper;
  model->bounds(dofs, lower, upper);
  const std::vector<std::string> names = model->parameter_names(dofs);
  archive::RunSummary on, inside, failed, unknown;
  on.run_id = "m1.SC.JT.anneal.s1";
  on.cell.model = "SC";
  on.best_parameters = upper;  // every parameter on its upper bound
  inside = on;
  inside.run_id = "m2.SC.JT.anneal.s1";
  inside.best_parameters = (lower + upper) / 2;
  failed = on;
  failed.status = archive::RunStatus::Failed;
  unknown = on;
  unknown.cell.model = "NOT-A-MODEL";
  const std::vector<std::string> w = run_bound_warnings({on, inside, failed, unknown});
  const std::vector<std::string> direct = bound_warnings(names, upper, lower, upper);
  ASSERT_FALSE(direct.empty());
  ASSERT_EQ(w.size(), direct.size());
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_EQ(w[i], "report: m1.SC.JT.anneal.s1: " + direct[i]);
  // At most max_lines lines, then a count of the rest.
  const std::vector<std::string> capped = run_bound_warnings({on, on, on}, 1);
  ASSERT_EQ(capped.size(), 2u);
  EXPECT_NE(capped[1].find(std::to_string(3 * direct.size() - 1) + " more"), std::string::npos) << capped[1];
}

}  // namespace
}  // namespace synergy::study
