// Paired statistics for model-selection reports (docs/study.md, "Statistics"): the Wilcoxon
// signed-rank test, Holm's correction, the BCa bootstrap interval of a ratio of paired means, the
// Friedman test with the Iman–Davenport F, and the Nemenyi critical difference (Demšar, JMLR 7,
// 2006). Everything is deterministic: the bootstrap draws from its own seeded stream, so a report
// is the same on any machine and thread count. Checked against scipy.stats (tests/study).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace synergy::study::stats {

/// Φ(x), the standard normal distribution function.
double normal_cdf(double x);
/// Φ⁻¹(p) for p in (0, 1), to a few ulps (Newton steps on erfc from a rational start);
/// −inf at 0, +inf at 1, NaN outside [0, 1].
double normal_quantile(double p);
/// P(X > x) for X ~ χ²(df): the regularised upper incomplete gamma Q(df/2, x/2).
double chi2_sf(double x, double df);
/// P(X > x) for X ~ F(d1, d2): the regularised incomplete beta I_{d2/(d2+d1·x)}(d2/2, d1/2).
double f_sf(double x, double d1, double d2);

/// Fewer pairs than this and no test is made ("too few pairs").
inline constexpr int kMinPairs = 6;
/// The exact null distribution is used up to this many pairs (with no ties and no zeros).
inline constexpr int kMaxExactPairs = 25;

/// The two-sided Wilcoxon signed-rank test of the differences b − a. Zero differences are dropped
/// (Wilcoxon's rule); with `pairs` < kMinPairs there is no p-value. Exact (the null distribution
/// of W+ by counting) when no difference is zero, none tie and n ≤ kMaxExactPairs; otherwise the
/// normal approximation with the tie-corrected variance n(n+1)(2n+1)/24 − Σ(t³ − t)/48 and a
/// continuity correction of ½ toward the mean. p = min(1, 2·min(P(W+ ≤ w), P(W+ ≥ w))) exactly,
/// 2·Φ(−|z|) approximately: as scipy.stats.wilcoxon(b, a, zero_method="wilcox",
/// correction=True, mode="exact" or "approx").
struct Wilcoxon {
  int pairs = 0;       ///< pairs given
  int n = 0;           ///< pairs with a non-zero difference (ranked)
  int zeros = 0;
  bool ties = false;   ///< some non-zero |differences| are equal
  double w_plus = 0, w_minus = 0;  ///< rank sums of the positive and negative differences
  bool exact = false;
  double z = 0;        ///< the approximation's statistic (0 when exact)
  double p = 0;        ///< two-sided p-value; NaN with too_few
  bool too_few = true;
  /// Matched-pairs rank-biserial correlation (W+ − W−)/(W+ + W−) in [−1, 1]: +1 when b > a on
  /// every pair (Kerby 2014); 0 when every difference is zero.
  double rank_biserial = 0;
};
Wilcoxon wilcoxon_signed_rank(std::span<const double> a, std::span<const double> b);

/// Holm's step-down adjustment of a family of p-values, in the given order: the i-th smallest
/// becomes max over j ≤ i of min(1, (m − j + 1)·p_(j)). NaNs (tests not made) stay NaN and do not
/// count in m.
std::vector<double> holm(std::span<const double> p);

/// A bootstrap interval of the relative change of paired means, mean(b)/mean(a) − 1.
struct Interval {
  double estimate = 0;  ///< on the pairs themselves
  double lo = 0, hi = 0;
  int resamples = 0;
  double level = 0.95;
};
/// The BCa interval (Efron 1987) over `resamples` resamples of pair indices drawn from
/// mt19937_64(seed): bias correction z0 = Φ⁻¹(share of resampled estimates below the estimate),
/// acceleration from the jackknife, ends at linearly interpolated order statistics (numpy's
/// default percentile). Needs 2 pairs or more (NaN ends otherwise) and mean(a) ≠ 0.
Interval bca_ratio_change(std::span<const double> a, std::span<const double> b, double level = 0.95,
                          int resamples = 10000, std::uint64_t seed = 1);

/// The median of `values` (the mean of the middle two for an even count) with its percentile
/// bootstrap interval: `resamples` resamples of the values drawn from mt19937_64(seed), ends at
/// linearly interpolated order statistics of the resampled medians (as
/// scipy.stats.bootstrap(method="percentile")). Needs 2 values or more (NaN ends otherwise).
Interval bootstrap_median(std::span<const double> values, double level = 0.95, int resamples = 10000,
                          std::uint64_t seed = 1);

/// The Friedman test of k treatments over N blocks (rows: blocks; columns: treatments; smaller is
/// better, ranked 1 within its block, ties at their mean rank): χ²_F with the tie correction
/// (as scipy.stats.friedmanchisquare), its χ²(k − 1) p-value, and the Iman–Davenport
/// F = (N − 1)χ²_F / (N(k − 1) − χ²_F) with its F(k − 1, (k − 1)(N − 1)) p-value.
struct Friedman {
  int blocks = 0, treatments = 0;
  std::vector<double> mean_ranks;  ///< one per treatment
  double chi2 = 0, chi2_p = 1;
  double f = 0, f_p = 1;
  double df1 = 0, df2 = 0;
};
/// Needs k ≥ 2 treatments and N ≥ 2 blocks of finite values; throws std::invalid_argument otherwise.
Friedman friedman(const Eigen::MatrixXd& values);

/// q with P(R ≤ q) = p, R the range of k independent standard normals (the studentized range at
/// infinite degrees of freedom), by bisection on its integral; k in [2, 100].
double studentized_range_quantile(double p, int k);
/// Nemenyi's critical difference of mean ranks, q_α·√(k(k+1)/(6N)) with q_α the studentized
/// range's upper-α quantile at infinite degrees of freedom over √2 (Demšar's table: 2.343 for k = 3
/// at α = 0.05).
double nemenyi_critical_difference(int k, int blocks, double alpha = 0.05);

}  // namespace synergy::study::stats
