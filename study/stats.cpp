#include <synergy/study/stats.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace synergy::study::stats {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double normal_pdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI); }

/// Ranks 1..n of `v` (ascending), ties at their mean rank; `tie_term` gets Σ(t³ − t) over tie groups.
std::vector<double> ranks(const std::vector<double>& v, double* tie_term = nullptr) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
  std::vector<double> r(v.size());
  double ties = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mean_rank;
    const double t = static_cast<double>(j - i + 1);
    ties += t * t * t - t;
    i = j + 1;
  }
  if (tie_term) *tie_term = ties;
  return r;
}

/// Regularised lower incomplete gamma P(a, x) by its series (x < a + 1).
double gamma_p_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-17) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

/// Regularised upper incomplete gamma Q(a, x) by its continued fraction (x ≥ a + 1; Lentz).
double gamma_q_fraction(double a, double x) {
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

/// The continued fraction of the incomplete beta (Lentz).
double beta_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < 100000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return h;
}

/// Regularised incomplete beta I_x(a, b).
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(a, b, x) / a;
  return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

/// numpy's default percentile of sorted values: linear between order statistics.
double percentile_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty() || !std::isfinite(q)) return kNaN;
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normal_quantile(double p) {
  if (std::isnan(p) || p < 0 || p > 1) return kNaN;
  if (p == 0) return -kInf;
  if (p == 1) return kInf;
  if (p == 0.5) return 0.0;
  if (p > 0.5) return -normal_quantile(1.0 - p);
  // Abramowitz & Stegun 26.2.23 (error < 4.5e-4), then Halley steps on Φ(x) − p.
  const double t = std::sqrt(-2.0 * std::log(p));
  double x = -(t - (2.515517 + 0.802853 * t + 0.010328 * t * t) / (1.0 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t * t * t));
  for (int i = 0; i < 4; ++i) {
    const double e = normal_cdf(x) - p;
    const double u = e / normal_pdf(x);
    x -= u / (1.0 + 0.5 * x * u);
  }
  return x;
}

double chi2_sf(double x, double df) {
  if (std::isnan(x) || !(df > 0)) return kNaN;
  if (x <= 0) return 1.0;
  if (std::isinf(x)) return 0.0;
  const double a = 0.5 * df, h = 0.5 * x;
  return h < a + 1.0 ? 1.0 - gamma_p_series(a, h) : gamma_q_fraction(a, h);
}

double f_sf(double x, double d1, double d2) {
  if (std::isnan(x) || !(d1 > 0) || !(d2 > 0)) return kNaN;
  if (x <= 0) return 1.0;
  if (std::isinf(x)) return 0.0;
  return incomplete_beta(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * x));
}

Wilcoxon wilcoxon_signed_rank(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) throw std::invalid_argument("wilcoxon_signed_rank: " + std::to_string(a.size()) + " and " +
                                                        std::to_string(b.size()) + " values are not pairs");
  Wilcoxon w;
  w.pairs = static_cast<int>(a.size());
  std::vector<double> d, magnitude;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double di = b[i] - a[i];
    if (!std::isfinite(di)) throw std::invalid_argument("wilcoxon_signed_rank: pair " + std::to_string(i) + " is not finite");
    if (di == 0) {
      ++w.zeros;
      continue;
    }
    d.push_back(di);
    magnitude.push_back(std::abs(di));
  }
  w.n = static_cast<int>(d.size());
  double tie_term = 0;
  const std::vector<double> r = ranks(magnitude, &tie_term);
  w.ties = tie_term > 0;
  for (std::size_t i = 0; i < d.size(); ++i) (d[i] > 0 ? w.w_plus : w.w_minus) += r[i];
  w.rank_biserial = w.n > 0 ? (w.w_plus - w.w_minus) / (w.w_plus + w.w_minus) : 0.0;
  w.too_few = w.pairs < kMinPairs;
  if (w.too_few) {
    w.p = kNaN;
    return w;
  }
  if (w.n == 0) {  // every difference zero: no evidence either way
    w.p = 1.0;
    return w;
  }
  const double n = w.n, mean = n * (n + 1) / 4;
  w.exact = w.zeros == 0 && !w.ties && w.n <= kMaxExactPairs;
  if (w.exact) {
    // Counts of the 2^n sign patterns by their W+ (exact in doubles up to 2^53).
    const int top = w.n * (w.n + 1) / 2;
    std::vector<double> count(static_cast<std::size_t>(top) + 1, 0.0);
    count[0] = 1;
    for (int i = 1; i <= w.n; ++i)
      for (int s = top; s >= i; --s) count[static_cast<std::size_t>(s)] += count[static_cast<std::size_t>(s - i)];
    const int t = static_cast<int>(std::lround(w.w_plus));
    double below = 0, above = 0;
    for (int s = 0; s <= top; ++s) (s <= t ? below : above) += count[static_cast<std::size_t>(s)];
    above += count[static_cast<std::size_t>(t)];  // P(W+ ≥ t) includes t
    const double total = std::ldexp(1.0, w.n);
    w.p = std::min(1.0, 2.0 * std::min(below, above) / total);
    return w;
  }
  const double sd = std::sqrt(n * (n + 1) * (2 * n + 1) / 24.0 - tie_term / 48.0);
  const double t = std::min(w.w_plus, w.w_minus);
  const double correction = t > mean ? 0.5 : t < mean ? -0.5 : 0.0;
  w.z = sd > 0 ? (t - mean - correction) / sd : 0.0;
  w.p = std::min(1.0, 2.0 * normal_cdf(-std::abs(w.z)));
  return w;
}

std::vector<double> holm(std::span<const double> p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isnan(p[i])) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return p[i] < p[j]; });
  std::vector<double> out(p.size(), kNaN);
  const double m = static_cast<double>(order.size());
  double running = 0;
  for (std::size_t j = 0; j < order.size(); ++j) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(j)) * p[order[j]]));
    out[order[j]] = running;
  }
  return out;
}

Interval bca_ratio_change(std::span<const double> a, std::span<const double> b, double level, int resamples,
                          std::uint64_t seed) {
  if (a.size() != b.size()) throw std::invalid_argument("bca_ratio_change: unpaired values");
  if (!(level > 0 && level < 1) || resamples < 1) throw std::invalid_argument("bca_ratio_change: level in (0, 1), resamples >= 1");
  Interval out;
  out.level = level;
  out.resamples = resamples;
  const std::size_t n = a.size();
  const auto change = [](double sa, double sb) { return sb / sa - 1.0; };
  const double sum_a = std::accumulate(a.begin(), a.end(), 0.0), sum_b = std::accumulate(b.begin(), b.end(), 0.0);
  out.estimate = n ? change(sum_a, sum_b) : kNaN;
  if (n < 2 || sum_a == 0) {
    out.lo = out.hi = kNaN;
    return out;
  }
  std::mt19937_64 rng(seed);
  std::vector<double> theta(static_cast<std::size_t>(resamples));
  for (double& t : theta) {
    double sa = 0, sb = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(rng() % n);  // bias below n/2^64
      sa += a[i];
      sb += b[i];
    }
    t = change(sa, sb);
  }
  std::sort(theta.begin(), theta.end());
  if (theta.front() == theta.back()) {  // every resample the same: no spread to correct
    out.lo = out.hi = theta.front();
    return out;
  }
  const double below = static_cast<double>(std::lower_bound(theta.begin(), theta.end(), out.estimate) - theta.begin());
  const double z0 = normal_quantile(below / resamples);
  // The jackknife's acceleration.
  std::vector<double> jack(n);
  for (std::size_t i = 0; i < n; ++i) jack[i] = change(sum_a - a[i], sum_b - b[i]);
  const double jack_mean = std::accumulate(jack.begin(), jack.end(), 0.0) / static_cast<double>(n);
  double num = 0, den = 0;
  for (const double j : jack) {
    const double d = jack_mean - j;
    num += d * d * d;
    den += d * d;
  }
  const double accel = den > 0 ? num / (6.0 * std::pow(den, 1.5)) : 0.0;
  const auto end = [&](double alpha) {
    const double z = normal_quantile(alpha);
    return percentile_sorted(theta, normal_cdf(z0 + (z0 + z) / (1.0 - accel * (z0 + z))));
  };
  out.lo = end(0.5 * (1.0 - level));
  out.hi = end(0.5 * (1.0 + level));
  return out;
}

namespace {
double median_of(std::vector<double>& v) {
  const std::size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (n % 2 == 1) return upper;
  return 0.5 * (*std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)) + upper);
}
}  // namespace

Interval bootstrap_median(std::span<const double> values, double level, int resamples, std::uint64_t seed) {
  if (!(level > 0 && level < 1) || resamples < 1) throw std::invalid_argument("bootstrap_median: level in (0, 1), resamples >= 1");
  Interval out;
  out.level = level;
  out.resamples = resamples;
  const std::size_t n = values.size();
  std::vector<double> v(values.begin(), values.end());
  out.estimate = n ? median_of(v) : kNaN;
  if (n < 2) {
    out.lo = out.hi = kNaN;
    return out;
  }
  std::mt19937_64 rng(seed);
  std::vector<double> theta(static_cast<std::size_t>(resamples));
  for (double& t : theta) {
    for (std::size_t k = 0; k < n; ++k) v[k] = values[static_cast<std::size_t>(rng() % n)];
    t = median_of(v);
  }
  std::sort(theta.begin(), theta.end());
  out.lo = percentile_sorted(theta, 0.5 * (1.0 - level));
  out.hi = percentile_sorted(theta, 0.5 * (1.0 + level));
  return out;
}

Friedman friedman(const Eigen::MatrixXd& values) {
  const int n = static_cast<int>(values.rows()), k = static_cast<int>(values.cols());
  if (k < 2 || n < 2) throw std::invalid_argument("friedman: needs 2 or more treatments and blocks");
  if (!values.allFinite()) throw std::invalid_argument("friedman: a value is not finite");
  Friedman f;
  f.blocks = n;
  f.treatments = k;
  std::vector<double> sum(static_cast<std::size_t>(k), 0.0);
  double ties = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<double> row(static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) row[static_cast<std::size_t>(j)] = values(i, j);
    double t = 0;
    const std::vector<double> r = ranks(row, &t);
    ties += t;
    for (int j = 0; j < k; ++j) sum[static_cast<std::size_t>(j)] += r[static_cast<std::size_t>(j)];
  }
  const double N = n, K = k;
  double squares = 0;
  for (const double s : sum) squares += s * s;
  const double c = 1.0 - ties / (K * (K * K - 1.0) * N);
  f.chi2 = c > 0 ? (12.0 / (K * N * (K + 1.0)) * squares - 3.0 * N * (K + 1.0)) / c : 0.0;
  f.chi2_p = chi2_sf(f.chi2, K - 1.0);
  for (const double s : sum) f.mean_ranks.push_back(s / N);
  f.df1 = K - 1.0;
  f.df2 = (K - 1.0) * (N - 1.0);
  const double den = N * (K - 1.0) - f.chi2;
  f.f = den > 0 ? (N - 1.0) * f.chi2 / den : kInf;
  f.f_p = f_sf(f.f, f.df1, f.df2);
  return f;
}

double studentized_range_quantile(double p, int k) {
  if (k < 2 || k > 100 || !(p > 0 && p < 1)) throw std::invalid_argument("studentized_range_quantile: k in [2, 100], p in (0, 1)");
  // P(R ≤ q) = k ∫ φ(z) (Φ(z) − Φ(z − q))^(k−1) dz, by Simpson's rule on [−9, 9] (φ(9) ≈ 1e-18).
  const auto cdf = [k](double q) {
    constexpr int steps = 4000;
    constexpr double lo = -9.0, hi = 9.0, h = (hi - lo) / steps;
    double s = 0;
    for (int i = 0; i <= steps; ++i) {
      const double z = lo + i * h;
      const double f = normal_pdf(z) * std::pow(normal_cdf(z) - normal_cdf(z - q), k - 1);
      s += (i == 0 || i == steps ? 1.0 : i % 2 ? 4.0 : 2.0) * f;
    }
    return k * s * h / 3.0;
  };
  double lo = 0.0, hi = 30.0;
  for (int i = 0; i < 60 && hi - lo > 1e-13; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double nemenyi_critical_difference(int k, int blocks, double alpha) {
  if (blocks < 1) throw std::invalid_argument("nemenyi_critical_difference: blocks >= 1");
  const double q = studentized_range_quantile(1.0 - alpha, k) / std::sqrt(2.0);
  return q * std::sqrt(k * (k + 1.0) / (6.0 * blocks));
}

}  // namespace synergy::study::stats
