// The report's statistics (study/stats.hpp) against hand-computed cases, published tables and an
// independent implementation, scipy.stats (Debian's python3-scipy), run as a child process.
#include <synergy/study/stats.hpp>

#include <numeric>

#include <synergy/core/errors.hpp>
#include <synergy/study/report.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace synergy::study::stats {
namespace {

std::string list(const std::vector<double>& v) {
  std::ostringstream o;
  o.precision(17);
  o << "[";
  for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]";
  return o.str();
}

/// Runs a Python program with scipy and returns the numbers it prints, one per line; empty when
/// /usr/bin/python3 or scipy is missing (the test then skips, and fails under CI=true).
std::vector<double> scipy(const std::string& program) {
  // Debian's interpreter, where python3-scipy installs (not a pyenv or venv one on PATH).
  const std::string command = "/usr/bin/python3 -c '" + program + "' 2>/dev/null";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::vector<double> out;
  if (!pipe) return out;
  char line[256];
  while (std::fgets(line, sizeof line, pipe)) out.push_back(std::strtod(line, nullptr));
  ::pclose(pipe);
  return out;
}

#define REQUIRE_SCIPY(values, count)                                                         \
  if ((values).size() != (count)) {                                                          \
    const char* ci_ = std::getenv("CI");                                                     \
    if (ci_ && std::string(ci_) == "true") GTEST_FAIL() << "CI needs python3-scipy";         \
    GTEST_SKIP() << "python3-scipy not installed (scripts/setup-debian.sh installs it)";     \
  }

TEST(Stats, NormalDistributionAndItsInverse) {
  EXPECT_NEAR(normal_cdf(1.959963984540054), 0.975, 1e-15);
  for (const double p : {1e-300, 1e-20, 1e-8, 0.001, 0.025, 0.3, 0.5, 0.7, 0.975, 0.999999})
    EXPECT_NEAR(normal_cdf(normal_quantile(p)) / p, 1.0, 1e-12) << p;
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-13);
  EXPECT_EQ(normal_quantile(0.5), 0.0);
  EXPECT_TRUE(std::isinf(normal_quantile(0)) && std::isnan(normal_quantile(1.5)));
}

TEST(Stats, WilcoxonByHand) {
  // Differences 1..6, all positive: W+ = 21, exact P(W+ = 21) = 1/64, two-sided 2/64.
  const std::vector<double> a(6, 0.0), b{1, 2, 3, 4, 5, 6};
  const Wilcoxon w = wilcoxon_signed_rank(a, b);
  EXPECT_TRUE(w.exact);
  EXPECT_EQ(w.w_plus, 21);
  EXPECT_EQ(w.w_minus, 0);
  EXPECT_DOUBLE_EQ(w.p, 2.0 / 64);
  EXPECT_EQ(w.rank_biserial, 1.0);
  // Five pairs: too few for a p-value.
  const Wilcoxon few = wilcoxon_signed_rank(std::vector<double>(5, 0.0), std::vector<double>{1, 2, 3, 4, 5});
  EXPECT_TRUE(few.too_few);
  EXPECT_TRUE(std::isnan(few.p));
  EXPECT_THROW(wilcoxon_signed_rank(a, std::vector<double>{1.0}), std::invalid_argument);
}

TEST(Stats, HolmByHand) {
  const std::vector<double> p{0.01, 0.04, 0.03, NAN, 0.5};
  const std::vector<double> h = holm(p);
  EXPECT_DOUBLE_EQ(h[0], 0.04);  // 4 × 0.01
  EXPECT_DOUBLE_EQ(h[2], 0.09);  // 3 × 0.03
  EXPECT_DOUBLE_EQ(h[1], 0.09);  // max(2 × 0.04, 0.09)
  EXPECT_TRUE(std::isnan(h[3]));
  EXPECT_DOUBLE_EQ(h[4], 0.5);
}

TEST(Stats, CriticalDifferencesMatchDemsarsTable) {
  // Demšar (2006), Table 5(a): q_0.05 for k = 2..10, to its three decimals.
  const double q05[] = {1.960, 2.343, 2.569, 2.728, 2.850, 2.949, 3.031, 3.102, 3.164};
  for (int k = 2; k <= 10; ++k) {
    const double q = studentized_range_quantile(0.95, k) / std::sqrt(2.0);
    EXPECT_NEAR(q, q05[k - 2], 1e-3) << k;
  }
  EXPECT_NEAR(nemenyi_critical_difference(4, 14), 2.569 * std::sqrt(4 * 5 / (6.0 * 14)), 1e-3);
  EXPECT_NEAR(studentized_range_quantile(0.95, 2), 1.959963984540054 * std::sqrt(2.0), 1e-9);
}

TEST(Stats, WilcoxonAgreesWithScipyExactAndApproximate) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<std::vector<double>> as, bs;
  for (const int n : {6, 12, 25, 26, 60}) {  // exact up to 25, then the approximation
    std::vector<double> a(n), b(n);
    for (int i = 0; i < n; ++i) a[i] = noise(rng), b[i] = a[i] + 0.4 + noise(rng);
    as.push_back(a), bs.push_back(b);
  }
  // Ties and zeros: the approximation with its corrections at any n.
  as.push_back({1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  bs.push_back({1.5, 2.5, 3, 5, 6, 6.5, 8, 9.5, 9, 12});
  std::string program = "import numpy as np, scipy.stats as s\n";
  for (std::size_t i = 0; i < as.size(); ++i) {
    const bool exact = i < 3;
    program += "r = s.wilcoxon(np.array(" + list(bs[i]) + "), np.array(" + list(as[i]) +
               "), zero_method=\"wilcox\", correction=True, mode=\"" + (exact ? "exact" : "approx") +
               "\")\nprint(repr(float(r.pvalue)))\n";
  }
  const std::vector<double> expected = scipy(program);
  REQUIRE_SCIPY(expected, as.size());
  for (std::size_t i = 0; i < as.size(); ++i) {
    const Wilcoxon w = wilcoxon_signed_rank(as[i], bs[i]);
    EXPECT_EQ(w.exact, i < 3) << i;
    EXPECT_NEAR(w.p, expected[i], 1e-9 * std::max(1.0, expected[i])) << i << " n " << w.n;
  }
}

TEST(Stats, FriedmanAgreesWithScipy) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::MatrixXd v(14, 4);
  for (int i = 0; i < v.rows(); ++i)
    for (int j = 0; j < v.cols(); ++j) v(i, j) = 0.3 * j + noise(rng);
  v(3, 1) = v(3, 2);  // a tie
  std::string program = "import scipy.stats as s\nr = s.friedmanchisquare(";
  for (int j = 0; j < v.cols(); ++j) {
    std::vector<double> column(v.col(j).data(), v.col(j).data() + v.rows());
    program += (j ? ", " : "") + list(column);
  }
  program += ")\nprint(repr(float(r.statistic)))\nprint(repr(float(r.pvalue)))\n"
             "print(repr(float(s.f.sf(2.5, 3, 39))))\nprint(repr(float(s.chi2.sf(7.3, 5))))\n";
  const std::vector<double> expected = scipy(program);
  REQUIRE_SCIPY(expected, 4u);
  const Friedman f = friedman(v);
  EXPECT_NEAR(f.chi2, expected[0], 1e-9);
  EXPECT_NEAR(f.chi2_p, expected[1], 1e-12);
  EXPECT_NEAR(f_sf(2.5, 3, 39), expected[2], 1e-12);
  EXPECT_NEAR(chi2_sf(7.3, 5), expected[3], 1e-12);
  double ranks = 0;
  for (const double r : f.mean_ranks) ranks += r;
  EXPECT_NEAR(ranks, 4 * 5 / 2.0, 1e-12);  // mean ranks sum to k(k+1)/2
  EXPECT_NEAR(f.f, 13 * f.chi2 / (14 * 3 - f.chi2), 1e-12);  // Iman–Davenport, N = 14, k = 4
  EXPECT_NEAR(f.f_p, f_sf(f.f, 3, 39), 0);
}

TEST(Stats, StudentizedRangeAgreesWithScipy) {
  const std::vector<double> expected = scipy(
      "import numpy as np, scipy.stats as s\n"
      "for k in (3, 5, 9): print(repr(float(s.studentized_range.ppf(0.95, k, np.inf))))\n");
  REQUIRE_SCIPY(expected, 3u);
  EXPECT_NEAR(studentized_range_quantile(0.95, 3), expected[0], 1e-6);
  EXPECT_NEAR(studentized_range_quantile(0.95, 5), expected[1], 1e-6);
  EXPECT_NEAR(studentized_range_quantile(0.95, 9), expected[2], 1e-6);
}

TEST(Stats, BcaIntervalAgreesWithScipyWithinItsMonteCarloError) {
  std::mt19937 rng(9);
  std::lognormal_distribution<double> d(-3.0, 0.4);
  std::vector<double> a(40), b(40);
  for (int i = 0; i < 40; ++i) a[i] = d(rng), b[i] = 0.8 * a[i] * std::exp(0.2 * std::normal_distribution<double>()(rng));
  const Interval ours = bca_ratio_change(a, b, 0.95, 10000, 7);
  EXPECT_NEAR(ours.estimate, std::accumulate(b.begin(), b.end(), 0.0) / std::accumulate(a.begin(), a.end(), 0.0) - 1, 1e-15);
  EXPECT_LT(ours.lo, ours.estimate);
  EXPECT_GT(ours.hi, ours.estimate);
  // Seeded: the same interval every time.
  const Interval again = bca_ratio_change(a, b, 0.95, 10000, 7);
  EXPECT_EQ(ours.lo, again.lo);
  EXPECT_EQ(ours.hi, again.hi);
  const std::vector<double> expected = scipy(
      "import numpy as np, scipy.stats as s\na = np.array(" + list(a) + ")\nb = np.array(" + list(b) +
      ")\nr = s.bootstrap((a, b), lambda x, y, axis=-1: np.mean(y, axis=axis) / np.mean(x, axis=axis) - 1, "
      "paired=True, vectorized=True, n_resamples=100000, method=\"BCa\", random_state=1)\n"
      "print(repr(float(r.confidence_interval.low)))\nprint(repr(float(r.confidence_interval.high)))\n");
  REQUIRE_SCIPY(expected, 2u);
  // 10⁴ resamples: the ends' Monte-Carlo error is a few per cent of the interval's width.
  const double width = expected[1] - expected[0];
  EXPECT_NEAR(ours.lo, expected[0], 0.05 * width);
  EXPECT_NEAR(ours.hi, expected[1], 0.05 * width);
}

TEST(Stats, MedianIntervalAgreesWithScipyWithinItsMonteCarloError) {
  EXPECT_EQ(bootstrap_median(std::vector<double>{3, 1, 2}).estimate, 2.0);
  EXPECT_EQ(bootstrap_median(std::vector<double>{4, 1, 3, 2}).estimate, 2.5);
  EXPECT_TRUE(std::isnan(bootstrap_median(std::vector<double>{1}).lo));
  std::mt19937 rng(4);
  std::exponential_distribution<double> d(5.0);
  std::vector<double> v(60);
  for (double& x : v) x = d(rng);
  const Interval ours = bootstrap_median(v, 0.95, 10000, 3);
  EXPECT_EQ(ours.lo, bootstrap_median(v, 0.95, 10000, 3).lo);  // seeded
  EXPECT_LE(ours.lo, ours.estimate);
  EXPECT_GE(ours.hi, ours.estimate);
  const std::vector<double> expected = scipy(
      "import numpy as np, scipy.stats as s\nv = np.array(" + list(v) +
      ")\nr = s.bootstrap((v,), np.median, n_resamples=100000, method=\"percentile\", random_state=1)\n"
      "print(repr(float(np.median(v))))\nprint(repr(float(r.confidence_interval.low)))\n"
      "print(repr(float(r.confidence_interval.high)))\n");
  REQUIRE_SCIPY(expected, 3u);
  EXPECT_NEAR(ours.estimate, expected[0], 1e-15);
  const double width = expected[2] - expected[1];
  EXPECT_NEAR(ours.lo, expected[1], 0.06 * width);
  EXPECT_NEAR(ours.hi, expected[2], 0.06 * width);
}

}  // namespace
}  // namespace synergy::study::stats

namespace synergy::study {
namespace {

// The report pairs training sets (each the mean over its seeds), tests each model step and corrects
// over the steps of one optimiser and searcher.
TEST(ReportStatistics, EachStepCarriesItsTestIntervalAndHolmCorrectedP) {
  std::vector<archive::RunSummary> runs;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.02, 0.08);
  std::vector<double> sa, sb, sc;
  for (int set = 0; set < 9; ++set) {
    const double base = u(rng);
    for (const auto& [model, factor] : {std::pair{"SA", 1.0}, {"SB", 0.7}, {"SC", 0.69}}) {
      double mean = 0;
      for (const std::uint64_t seed : {1u, 2u}) {
        archive::RunSummary r;
        r.cell = {model, "JT", "anneal", "set" + std::to_string(set), seed, archive::RunRole::Fit, {}, {}};
        r.run_id = "set" + std::to_string(set) + "." + model + ".s" + std::to_string(seed);
        r.best_distance = base * factor * (1 + 0.01 * static_cast<double>(seed)) + (std::string(model) == "SC" ? 0.002 * u(rng) - 1e-4 : 0);
        mean += r.best_distance / 2;
        runs.push_back(r);
      }
      (std::string(model) == "SA" ? sa : std::string(model) == "SB" ? sb : sc).push_back(mean);
    }
  }
  const Report rep = build_report(runs, "SC");
  ASSERT_EQ(rep.model_sequence.size(), 2u);
  const Reduction& ab = rep.model_sequence[0];
  const Reduction& bc = rep.model_sequence[1];
  EXPECT_EQ(ab.paired, 9);
  const stats::Wilcoxon wab = stats::wilcoxon_signed_rank(sa, sb), wbc = stats::wilcoxon_signed_rank(sb, sc);
  EXPECT_EQ(ab.test.p, wab.p);
  EXPECT_EQ(bc.test.p, wbc.p);
  const std::vector<double> holm = stats::holm(std::vector<double>{wab.p, wbc.p});
  EXPECT_EQ(ab.p_holm, holm[0]);
  EXPECT_EQ(bc.p_holm, holm[1]);
  EXPECT_NEAR(ab.change.estimate, -0.3, 1e-12);
  EXPECT_LT(ab.change.hi, 0);  // every set improves by 30%: the interval excludes 0
  EXPECT_EQ(ab.change.resamples, kBootstrapResamples);
  std::ostringstream text;
  write_report_text(text, rep);
  EXPECT_NE(text.str().find("SA -> SB                    n=9        "), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("Wilcoxon p = 0.0078 (Holm), r = -1.00: significant"), std::string::npos) << text.str();
  std::ostringstream json;
  write_report_json(json, rep);
  EXPECT_NE(json.str().find("\"p_holm\":"), std::string::npos);
  EXPECT_NE(json.str().find("\"change_ci95_percent\":["), std::string::npos);
}

/// Runs of `models` on `sets` training sets, one seed: the distance of model m on set i is
/// distance(m, i).
template <class F>
std::vector<archive::RunSummary> runs_of(const std::vector<std::string>& models, int sets, F distance,
                                         const std::vector<std::string>& subjects = {}) {
  std::vector<archive::RunSummary> runs;
  for (int set = 0; set < sets; ++set)
    for (std::size_t m = 0; m < models.size(); ++m) {
      archive::RunSummary r;
      r.cell = {models[m], "JT", "anneal", "set" + std::to_string(set), 1, archive::RunRole::Fit, {}, {}};
      if (!subjects.empty()) r.cell.extra["subject"] = subjects[static_cast<std::size_t>(set) % subjects.size()];
      r.run_id = r.cell.training_set + "." + models[m];
      r.best_distance = distance(m, set);
      runs.push_back(r);
    }
  return runs;
}

// Three or more models are ranked per optimiser and searcher: the Friedman test over the training
// sets, Nemenyi's critical difference at the report's level and Holm-corrected pairwise Wilcoxon tests.
TEST(ReportStatistics, ThreeModelsOrMoreAreRankedWithFriedmanAndNemenyi) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.004);
  const std::vector<std::string> models{"SA", "SB", "SC", "SD"};
  Eigen::MatrixXd v(12, 4);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 4; ++j) v(i, j) = 0.05 - 0.006 * j + noise(rng);
  const Report rep = build_report(runs_of(models, 12, [&](std::size_t m, int set) { return v(set, static_cast<Eigen::Index>(m)); }));
  ASSERT_EQ(rep.rankings.size(), 1u);
  const Ranking& r = rep.rankings[0];
  EXPECT_EQ(r.models, models);
  EXPECT_EQ(r.blocks, 12);
  EXPECT_FALSE(r.too_few);
  const stats::Friedman f = stats::friedman(v);
  EXPECT_EQ(r.test.chi2, f.chi2);
  EXPECT_EQ(r.test.mean_ranks, f.mean_ranks);
  EXPECT_EQ(r.critical_difference, stats::nemenyi_critical_difference(4, 12, 0.05));
  ASSERT_EQ(r.pairs.size(), 6u);
  std::vector<double> p;
  for (const Ranking::Pair& x : r.pairs) p.push_back(x.test.p);
  const std::vector<double> adjusted = stats::holm(p);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(r.pairs[i].p_holm, adjusted[i]);
  EXPECT_EQ(r.pairs[0].a, "SA");
  EXPECT_EQ(r.pairs[0].b, "SB");
  EXPECT_EQ(r.pairs[0].rank_gap, f.mean_ranks[1] - f.mean_ranks[0]);
  // A stricter level: a larger critical difference.
  const Report strict = build_report(runs_of(models, 12, [&](std::size_t m, int set) { return v(set, static_cast<Eigen::Index>(m)); }),
                                     "SC", 0.01);
  EXPECT_GT(strict.rankings[0].critical_difference, r.critical_difference);
  EXPECT_EQ(strict.alpha, 0.01);
  std::ostringstream text, csv, json;
  write_report_text(text, strict);
  write_report_csv(csv, strict);
  write_report_json(json, strict);
  EXPECT_NE(text.str().find("JT (anneal), 12 training sets: SA "), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("Nemenyi CD and Holm-corrected pairwise Wilcoxon at 0.01"), std::string::npos);
  EXPECT_NE(csv.str().find("\nrank,JT,anneal,SA,12,"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\nrank_pair,JT,anneal,SA,SB,12,"), std::string::npos) << csv.str();
  EXPECT_NE(json.str().find("\"rankings\":[{\"ik\":\"JT\",\"searcher\":\"anneal\",\"blocks\":12,\"test\":\"friedman\""),
            std::string::npos) << json.str();
  EXPECT_THROW(build_report(runs_of(models, 12, [](std::size_t, int) { return 0.05; }), "SC", 0.0), InputError);
  EXPECT_THROW(build_report(runs_of(models, 12, [](std::size_t, int) { return 0.05; }), "SC", 0.7), InputError);
  // Two models only, or fewer than six shared training sets: no test.
  EXPECT_TRUE(build_report(runs_of({"SA", "SC"}, 12, [](std::size_t m, int) { return m == 0 ? 0.05 : 0.04; })).rankings.empty());
  const Report few = build_report(runs_of(models, 5, [&](std::size_t m, int set) { return v(set, static_cast<Eigen::Index>(m)); }));
  ASSERT_EQ(few.rankings.size(), 1u);
  EXPECT_TRUE(few.rankings[0].too_few);
  std::ostringstream few_text;
  write_report_text(few_text, few);
  EXPECT_NE(few_text.str().find("too few training sets for a test"), std::string::npos) << few_text.str();
}

// A step whose sign differs between subjects is a warning naming each subject's change.
TEST(ReportStatistics, AStepWhoseSignFlipsBetweenSubjectsIsWarned) {
  // SB better than SA on S01's sets, worse on S02's.
  const auto distance = [](std::size_t m, int set) { return m == 0 ? 0.05 : (set % 2 == 0 ? 0.04 : 0.06); };
  const Report rep = build_report(runs_of({"SA", "SB"}, 12, distance, {"S01", "S02"}), "SB");
  std::string all;
  for (const std::string& w : rep.warnings) all += w + "\n";
  EXPECT_NE(all.find("report: the sign of JT (anneal): SA -> SB differs between subjects (S01 -20.0% (n=6), S02 +20.0% (n=6))"),
            std::string::npos) << all;
  // The same sign for both subjects: no warning.
  const Report same = build_report(runs_of({"SA", "SB"}, 12, [](std::size_t m, int set) { return m == 0 ? 0.05 : 0.04 + 0.001 * set; },
                                           {"S01", "S02"}), "SB");
  for (const std::string& w : same.warnings) EXPECT_EQ(w.find("between subjects"), std::string::npos) << w;
}

}  // namespace
}  // namespace synergy::study
