// The batched kernel (core/batch_scorer.hpp), written once over K lanes of doubles and built once
// per instruction set: each core/batch_kernel_*.cpp defines SYNERGY_BATCH_NS (a namespace of its
// own, so no inline function is shared between objects built with different flags) and
// SYNERGY_BATCH_LANES, then includes this file. Lane arithmetic is plain loops over K that the
// compiler turns into SIMD instructions; the build gives these files -ffp-contract=off and
// -fno-math-errno, so every lane operation is one IEEE-exact +, −, ×, ÷, √, compare or select, and
// a lane's result never depends on the other lanes or on the instruction set.
//
// The loop is Controller::run in scoring mode with score_against's sink (core/controller.cpp):
// keep the two in step.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include <synergy/core/batch_kernel.hpp>

namespace synergy::batch_detail::SYNERGY_BATCH_NS {
namespace {

constexpr int K = SYNERGY_BATCH_LANES;

// One lane per element: GCC's vector types, which live in SIMD registers (a struct of K doubles
// makes every operation a round trip through the stack), with +, −, ×, ÷, compares and selects
// built in.
typedef double V __attribute__((vector_size(8 * K)));
typedef std::int64_t Mask __attribute__((vector_size(8 * K)));  // all ones or zero per lane

#define SYNERGY_LANES for (int i = 0; i < K; ++i)

/// x in every lane. A lane-by-lane fill is compiled into one masked insert per lane, so the
/// instruction set's broadcast is spelled out.
inline V bc(double x) {
#if defined(__AVX512F__) && SYNERGY_BATCH_LANES == 8
  return _mm512_set1_pd(x);
#elif defined(__AVX__) && SYNERGY_BATCH_LANES == 4
  return _mm256_set1_pd(x);
#elif defined(__SSE2__) && SYNERGY_BATCH_LANES == 2
  return _mm_set1_pd(x);
#else
  V r = {};
  SYNERGY_LANES r[i] = x;
  return r;
#endif
}
inline V vsqrt(const V& a) {
#if defined(__AVX512F__) && SYNERGY_BATCH_LANES == 8
  return _mm512_sqrt_pd(a);
#elif defined(__AVX__) && SYNERGY_BATCH_LANES == 4
  return _mm256_sqrt_pd(a);
#else
  V r = {};
  SYNERGY_LANES r[i] = std::sqrt(a[i]);
  return r;
#endif
}
/// |a|: the sign bit cleared.
inline V vabs(const V& a) {
  constexpr std::int64_t kMagnitude = 0x7fffffffffffffff;
  return reinterpret_cast<V>(reinterpret_cast<Mask>(a) & kMagnitude);
}
inline V sel(const Mask& m, const V& a, const V& b) { return m ? a : b; }
/// Eigen's cwiseMax and cwiseMin: std::max(a, b) = a < b ? b : a, std::min(a, b) = b < a ? b : a.
inline V vmax(const V& a, const V& b) { return sel(a < b, b, a); }
inline V vmin(const V& a, const V& b) { return sel(b < a, b, a); }
inline Mask lt(const V& a, const V& b) { return a < b; }
inline Mask le(const V& a, const V& b) { return a <= b; }
inline Mask gt(const V& a, const V& b) { return a > b; }
inline Mask ge(const V& a, const V& b) { return a >= b; }
inline Mask eq(const V& a, const V& b) { return a == b; }
/// Finite: x − x is 0 for a finite x and NaN for ±inf and NaN.
inline Mask finite(const V& a) { return (a - a) == bc(0.0); }
inline bool any(const Mask& a) {
  std::int64_t r = 0;
  SYNERGY_LANES r |= a[i];
  return r != 0;
}
inline Mask no_lanes() {
  Mask r = {};
  SYNERGY_LANES r[i] = 0;
  return r;
}

/// Round to nearest, ties to even, for |x| < 2^51: (x + 1.5·2^52) − 1.5·2^52.
inline V round_nearest(const V& x) {
  constexpr double kMagic = 6755399441055744.0;
  return (x + kMagic) - kMagic;
}

/// The lanes of `big` by libm. Out of line and only called for such lanes: inlined, the compiler
/// may call libm for every lane and select (sin and cos have no side effects without errno).
[[gnu::noinline, gnu::cold]] void libm_sincos(const V& x, const Mask& big, V& s, V& c) {
  for (int i = 0; i < K; ++i)
    if (big[i]) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
}

/// sin and cos: x = k·π/2 + r with a three-part Cody–Waite π/2 (fdlibm's, 33 bits each, so k·P1
/// and k·P2 are exact for |k| < 2^20), then Taylor polynomials on |r| ≤ π/4 to degree 15 (sin) and
/// 16 (cos), whose truncation error is below 6e-17 relative. |x| > 1e5 (outside any joint range)
/// and non-finite lanes go to libm.
inline void vsincos(const V& x, V& s, V& c) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double P1 = 1.57079632673412561417e+00, P2 = 6.07710050630396597660e-11,
                   P3 = 2.02226624871116645580e-21;
  const V k = round_nearest(x * bc(kTwoOverPi));
  const V r = ((x - k * bc(P1)) - k * bc(P2)) - k * bc(P3);
  // The polynomials in z = r² by Estrin's scheme (pairs, then z², z⁴): a short dependency chain,
  // so the seven angles of a frame overlap in the pipeline instead of waiting on Horner's steps.
  const V z = r * r, z2 = z * z, z4 = z2 * z2;
  const V s01 = bc(-1.0 / 6.0) + z * bc(1.0 / 120.0), s23 = bc(-1.0 / 5040.0) + z * bc(1.0 / 362880.0),
          s45 = bc(-1.0 / 39916800.0) + z * bc(1.0 / 6227020800.0);
  const V sin_poly = (s01 + z2 * s23) + z4 * (s45 + z2 * bc(-1.0 / 1307674368000.0));
  const V sp = r + (r * z) * sin_poly;
  const V c01 = bc(-0.5) + z * bc(1.0 / 24.0), c23 = bc(-1.0 / 720.0) + z * bc(1.0 / 40320.0),
          c45 = bc(-1.0 / 3628800.0) + z * bc(1.0 / 479001600.0),
          c67 = bc(-1.0 / 87178291200.0) + z * bc(1.0 / 20922789888000.0);
  const V cos_poly = (c01 + z2 * c23) + z4 * (c45 + z2 * c67);
  const V cp = bc(1.0) + z * cos_poly;
  // Quadrant q = k mod 4, as doubles: floor(k/4) = round(k/4 − 0.375) for an integer k.
  const V q = k - bc(4.0) * round_nearest(k * bc(0.25) - bc(0.375));
  const Mask odd = eq(q, bc(1.0)) | eq(q, bc(3.0));
  const Mask neg_s = eq(q, bc(2.0)) | eq(q, bc(3.0));
  const Mask neg_c = eq(q, bc(1.0)) | eq(q, bc(2.0));
  s = sel(odd, cp, sp);
  c = sel(odd, sp, cp);
  s = sel(neg_s, -s, s);
  c = sel(neg_c, -c, c);
  const Mask big = ~lt(vabs(x), bc(1e5));
  if (any(big)) [[unlikely]]
    libm_sincos(x, big, s, c);
}

/// e^a for a ≤ 0: a = k·ln2 + r, |r| ≤ ln2/2, Taylor to degree 13 (truncation below 4e-18), times
/// 2^k built from its bits. a < −700 gives 0 (the true value is below 1e-304).
inline V vexp_nonpositive(const V& a) {
  constexpr double kInvLn2 = 1.44269504088896338700e+00;
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  const V b = vmax(a, bc(-700.0));
  const V k = round_nearest(b * bc(kInvLn2));
  const V r = (b - k * bc(kLn2Hi)) - k * bc(kLn2Lo);
  // Σ_{j≤13} r^j/j! by Estrin's scheme, as in vsincos.
  const V r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const auto pair = [&r](double c0, double c1) { return bc(c0) + r * bc(c1); };
  const V low = (pair(1.0, 1.0) + r2 * pair(0.5, 1.0 / 6.0)) +
                r4 * (pair(1.0 / 24.0, 1.0 / 120.0) + r2 * pair(1.0 / 720.0, 1.0 / 5040.0));
  const V high = (pair(1.0 / 40320.0, 1.0 / 362880.0) + r2 * pair(1.0 / 3628800.0, 1.0 / 39916800.0)) +
                 r4 * pair(1.0 / 479001600.0, 1.0 / 6227020800.0);
  const V p = low + r8 * high;
  // 2^k: k + 1023 + 2^52 holds k + 1023 in its low mantissa bits; shifted into the exponent.
  constexpr double kTwo52 = 4503599627370496.0;
  const std::uint64_t base = std::bit_cast<std::uint64_t>(kTwo52);
  V scale = {};
  SYNERGY_LANES {
    const std::uint64_t biased = std::bit_cast<std::uint64_t>(k[i] + (1023.0 + kTwo52)) - base;
    scale[i] = std::bit_cast<double>(biased << 52);
  }
  return sel(lt(a, bc(-700.0)), bc(0.0), p * scale);
}

/// The paper's sig(x) = 1/(1 + eˣ) as core::paper_sigmoid computes it: e/(1 + e) with e = e^(−x)
/// for x > 0, 1/(1 + eˣ) otherwise. The numerator is chosen first, so one division serves both
/// branches with the same result.
inline V vsigmoid(const V& x) {
  const V e = vexp_nonpositive(-vabs(x));
  return sel(gt(x, bc(0.0)), e, bc(1.0)) / (bc(1.0) + e);
}

/// core::min_jerk_bell in its order of operations: 16·τ²·(1 − τ)² for 0 ≤ τ < 1, else 0 (NaN
/// compares false, so it gives 0 as there).
inline V bell(const V& tau) {
  const V u = bc(1.0) - tau;
  return sel(ge(tau, bc(0.0)) & lt(tau, bc(1.0)), bc(16.0) * (tau * tau) * (u * u), bc(0.0));
}

/// Solves (G)y = d for a symmetric 3×3 G (g00, g01, g02, g11, g12, g22) by Cholesky, as Eigen's LLT
/// does; `ok` is cleared where a pivot is not positive.
inline void cholesky_solve(const V g[6], const V d[3], V y[3], Mask& ok) {
  const V zero = bc(0.0);
  ok = ok & gt(g[0], zero);
  const V l00 = vsqrt(g[0]);
  const V l10 = g[1] / l00, l20 = g[2] / l00;
  const V p1 = g[3] - l10 * l10;
  ok = ok & gt(p1, zero);
  const V l11 = vsqrt(p1);
  const V l21 = (g[4] - l20 * l10) / l11;
  const V p2 = (g[5] - l20 * l20) - l21 * l21;
  ok = ok & gt(p2, zero);
  const V l22 = vsqrt(p2);
  const V z0 = d[0] / l00;
  const V z1 = (d[1] - l10 * z0) / l11;
  const V z2 = ((d[2] - l20 * z0) - l21 * z1) / l22;
  y[2] = z2 / l22;
  y[1] = (z1 - l21 * y[2]) / l11;
  y[0] = ((z0 - l10 * y[1]) - l20 * y[2]) / l00;
}

void run(const Setup& s, const double* lane_params, double* out) {
  const int n = s.n;
  const int last = s.targets - 1;
  auto param = [&](int index) {
    const double* p = lane_params + static_cast<std::size_t>(index) * K;
    V r = {};
    SYNERGY_LANES r[i] = p[i];
    return r;
  };
  V theta[kMaxDofs];
  for (int d = 0; d < n; ++d) theta[d] = bc(s.theta0[d]);
  int active[K] = {};
  V begin = bc(0.0);       // frame each lane's sub-movement began at
  bool all_last = last == 0;  // every lane on the last target: the target is one constant
  Mask held = no_lanes(), failed = no_lanes();
  V total = bc(0.0);

  V jp[kMaxJoints][3], ee[3], axis[kMaxDofs][3], jac[kMaxDofs][3];
  V vel[kMaxDofs] = {};  // O(J, ΔX) of the current frame (zeroed once, not per frame)
  bool kinematics_current = false;
  V dx[3], err;
  const V tolerance = bc(s.tolerance);
  const double pair_count = static_cast<double>(s.pairs);

  for (int k = 0; k < s.frames; ++k) {
    if (!kinematics_current) {
      // Forward kinematics and the Jacobian (core/kinematics.cpp).
      V co[kMaxDofs], si[kMaxDofs];
      for (int d = 0; d < n; ++d) vsincos(theta[d], si[d], co[d]);
      V rot[3][3], pos[3];
      for (int r = 0; r < 3; ++r) {
        pos[r] = bc(0.0);
        for (int c = 0; c < 3; ++c) rot[r][c] = bc(r == c ? 1.0 : 0.0);
      }
      for (int j = 0; j < s.joints; ++j) {
        const double* o = s.offset[j];
        for (int r = 0; r < 3; ++r) pos[r] = pos[r] + ((rot[r][0] * bc(o[0]) + rot[r][1] * bc(o[1])) + rot[r][2] * bc(o[2]));
        for (int r = 0; r < 3; ++r) jp[j][r] = pos[r];
        for (int d = s.first_dof[j]; d < s.first_dof[j + 1]; ++d) {
          const double* a = s.axis[d];
          const int i = s.aligned[d];
          if (i >= 0) {
            const double sign = a[i];
            for (int r = 0; r < 3; ++r) axis[d][r] = sign * rot[r][i];
            const V c = co[d], sn = sign * si[d];
            const int u = (i + 1) % 3, l = (i + 2) % 3;
            for (int r = 0; r < 3; ++r) {
              const V cu = rot[r][u], cl = rot[r][l];
              rot[r][u] = c * cu + sn * cl;
              rot[r][l] = c * cl - sn * cu;
            }
          } else {
            for (int r = 0; r < 3; ++r)
              axis[d][r] = (rot[r][0] * bc(a[0]) + rot[r][1] * bc(a[1])) + rot[r][2] * bc(a[2]);
            // Rodrigues' formula (core::axis_angle), then rot · step.
            const V c = co[d], sn = si[d], v = bc(1.0) - c;
            V step[3][3];
            step[0][0] = c + bc(a[0] * a[0]) * v;
            step[0][1] = bc(a[0] * a[1]) * v - bc(a[2]) * sn;
            step[0][2] = bc(a[0] * a[2]) * v + bc(a[1]) * sn;
            step[1][0] = bc(a[1] * a[0]) * v + bc(a[2]) * sn;
            step[1][1] = c + bc(a[1] * a[1]) * v;
            step[1][2] = bc(a[1] * a[2]) * v - bc(a[0]) * sn;
            step[2][0] = bc(a[2] * a[0]) * v - bc(a[1]) * sn;
            step[2][1] = bc(a[2] * a[1]) * v + bc(a[0]) * sn;
            step[2][2] = c + bc(a[2] * a[2]) * v;
            V next[3][3];
            for (int r = 0; r < 3; ++r)
              for (int q = 0; q < 3; ++q)
                next[r][q] = (rot[r][0] * step[0][q] + rot[r][1] * step[1][q]) + rot[r][2] * step[2][q];
            for (int r = 0; r < 3; ++r)
              for (int q = 0; q < 3; ++q) rot[r][q] = next[r][q];
          }
        }
      }
      const double* e = s.end_offset;
      for (int r = 0; r < 3; ++r) ee[r] = pos[r] + ((rot[r][0] * bc(e[0]) + rot[r][1] * bc(e[1])) + rot[r][2] * bc(e[2]));
      for (int d = 0; d < n; ++d) {
        const V* p = jp[s.joint_of_dof[d]];
        const V l0 = ee[0] - p[0], l1 = ee[1] - p[1], l2 = ee[2] - p[2];
        const V* a = axis[d];
        jac[d][0] = a[1] * l2 - a[2] * l1;
        jac[d][1] = a[2] * l0 - a[0] * l2;
        jac[d][2] = a[0] * l1 - a[1] * l0;
      }
      kinematics_current = true;
    }

    // ΔX to each lane's active target, and the switch to the next target.
    auto error_to_target = [&] {
      for (int r = 0; r < 3; ++r) {
        V t = bc(s.target[last][r]);
        if (!all_last) SYNERGY_LANES t[i] = s.target[active[i]][r];
        dx[r] = t - ee[r];
      }
      err = vsqrt((dx[0] * dx[0] + dx[1] * dx[1]) + dx[2] * dx[2]);
    };
    error_to_target();
    if (!all_last) {
      bool switched = false;
      SYNERGY_LANES if (active[i] < last) {
        const int next = s.begin_frame[active[i] + 1];
        if ((next >= 0 && k >= next) || (next < 0 && err[i] <= s.tolerance)) {
          ++active[i];
          begin[i] = k;
          switched = true;
        }
      }
      if (switched) {
        error_to_target();
        all_last = true;
        SYNERGY_LANES all_last = all_last && active[i] == last;
      }
    }

    // The distance's frame: (1/P) Σ_p ‖x_p − captured_p(k)‖.
    V sum = bc(0.0);
    for (int q = 0; q < s.pairs; ++q) {
      const int p = s.pair_point[q];
      const V* x = p < s.joints ? jp[p] : ee;
      const double* c = s.captured + 3 * (static_cast<std::size_t>(k) * static_cast<std::size_t>(s.captured_points) +
                                           static_cast<std::size_t>(s.pair_captured[q]));
      const V d0 = x[0] - bc(c[0]), d1 = x[1] - bc(c[1]), d2 = x[2] - bc(c[2]);
      sum = sum + vsqrt((d0 * d0 + d1 * d1) + d2 * d2);
    }
    total = total + sum / bc(pair_count);
    if (k == s.frames - 1) break;

    if (s.hold) {
      Mask at_last = ~no_lanes();
      if (!all_last) SYNERGY_LANES at_last[i] = active[i] == last ? -1 : 0;
      held = held | (at_last & le(err, tolerance));
    }
    const Mask update = ~(held | failed);
    if (!any(update)) continue;  // Θ stays, and so do its kinematics

    // O(J, ΔX) (core/ik_optimiser.cpp).

    Mask ok = update;
    auto transpose_times = [&](const V y[3]) {
      for (int d = 0; d < n; ++d) vel[d] = (jac[d][0] * y[0] + jac[d][1] * y[1]) + jac[d][2] * y[2];
    };
    auto gram = [&](V g[6], double damping) {
      int e = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b, ++e) {
          V sum_ab = jac[0][a] * jac[0][b];
          for (int d = 1; d < n; ++d) sum_ab = sum_ab + jac[d][a] * jac[d][b];
          g[e] = a == b ? sum_ab + bc(damping) : sum_ab;
        }
    };
    switch (s.ik) {
      case Ik::JT: {
        transpose_times(dx);
        for (int d = 0; d < n; ++d) vel[d] = s.gain * vel[d];
        break;
      }
      case Ik::NJT: {
        transpose_times(dx);
        V sq = vel[0] * vel[0];
        for (int d = 1; d < n; ++d) sq = sq + vel[d] * vel[d];
        const V norm = vsqrt(sq);
        // At the target (or a singular pose where JᵀΔX vanishes) the lane stands still.
        const Mask zero = ~gt(norm, bc(1e-300));
        const V scale = bc(s.gain) / norm;
        for (int d = 0; d < n; ++d) vel[d] = sel(zero, bc(0.0), vel[d] * scale);
        ok = ok & ~(zero & ~finite(norm));
        break;
      }
      case Ik::DLS: {
        V g[6], y[3];
        gram(g, s.extra * s.extra);
        cholesky_solve(g, dx, y, ok);
        transpose_times(y);
        for (int d = 0; d < n; ++d) vel[d] = s.gain * vel[d];
        break;
      }
      case Ik::SVD: {
        V g[6], y[3];
        gram(g, 0.0);
        // The scalar optimiser solves by Cholesky when its eigenvalue estimate puts every σ² above
        // 4σ_min², and truncates otherwise. λ_min ≥ 4·det/trace² (the other two eigenvalues'
        // product is at most (trace/2)²): where that bound clears the threshold with a margin far
        // above the estimate's error, the lane is certainly on the Cholesky route; every other lane
        // is computed by the scalar optimiser itself.
        const V trace = (g[0] + g[3]) + g[5];
        const V det = (g[0] * (g[3] * g[5] - g[4] * g[4]) - g[1] * (g[1] * g[5] - g[4] * g[2])) +
                      g[2] * (g[1] * g[4] - g[3] * g[2]);
        const double min_sq = s.extra * s.extra;
        const Mask certain = gt(bc(4.0) * det / (trace * trace), bc(4.0 * min_sq) + bc(1e-10) * trace);
        Mask solved = ok & certain;
        cholesky_solve(g, dx, y, solved);
        transpose_times(y);
        for (int d = 0; d < n; ++d) vel[d] = s.gain * vel[d];
        const Mask scalar = ok & ~certain;
        if (any(scalar)) {
          SYNERGY_LANES if (scalar[i]) {
            double jl[3 * kMaxDofs], dl[3], vl[kMaxDofs];
            for (int d = 0; d < n; ++d)
              for (int r = 0; r < 3; ++r) jl[3 * d + r] = jac[d][r][i];
            for (int r = 0; r < 3; ++r) dl[r] = dx[r][i];
            const bool good = s.svd_lane(jl, dl, vl, n, s.gain, s.extra);
            for (int d = 0; d < n; ++d) vel[d][i] = vl[d];
            solved[i] = good ? -1 : 0;
          }
        }
        ok = solved;
        break;
      }
    }
    for (int d = 0; d < n; ++d) ok = ok & finite(vel[d]);

    // ΔΘ' = φ(t) ⊙ (M · ΔΘ) (core/synergy_model.cpp), then Θ += dt·ΔΘ' and the clamp.
    const int g = s.gain_kind == Gain::Shared ? 1 : s.gain_kind == Gain::PerDof ? n : n * n;
    V upd[kMaxDofs];
    switch (s.gain_kind) {
      case Gain::Shared: {
        const V p0 = param(0);
        for (int d = 0; d < n; ++d) upd[d] = p0 * vel[d];
        break;
      }
      case Gain::PerDof:
        for (int d = 0; d < n; ++d) upd[d] = param(d) * vel[d];
        break;
      case Gain::Full:
        for (int r = 0; r < n; ++r) {
          V acc = param(r * n) * vel[0];
          for (int c = 1; c < n; ++c) acc = acc + param(r * n + c) * vel[c];
          upd[r] = acc;
        }
        break;
    }
    if (s.time_kind != Time::Constant) {
      const V t = (bc(static_cast<double>(k)) - begin) * s.dt;
      if (s.time_kind == Time::SharedSigmoid) {
        const V phi = vsigmoid(-param(g + 1) * t + param(g));
        for (int d = 0; d < n; ++d) upd[d] = upd[d] * phi;
      } else if (s.time_kind == Time::MinJerk) {
        const V phi = bell(t / param(g));
        for (int d = 0; d < n; ++d) upd[d] = upd[d] * phi;
      } else if (s.time_kind == Time::Bell) {
        const V phi = bell((t - param(g)) / param(g + 1));
        for (int d = 0; d < n; ++d) upd[d] = upd[d] * phi;
      } else if (s.time_kind == Time::PerDofBell) {
        for (int d = 0; d < n; ++d) upd[d] = upd[d] * bell((t - param(g + d)) / param(g + n + d));
      } else {
        for (int d = 0; d < n; ++d) upd[d] = upd[d] * vsigmoid(-param(g + n + d) * t + param(g + d));
      }
    }
    V next[kMaxDofs];
    for (int d = 0; d < n; ++d) {
      next[d] = theta[d] + s.dt * upd[d];
      ok = ok & finite(next[d]);
    }
    for (int d = 0; d < n; ++d) {
      if (s.clamp) next[d] = vmin(vmax(next[d], bc(s.lower[d])), bc(s.upper[d]));
      theta[d] = sel(ok, next[d], theta[d]);
    }
    failed = failed | (update & ~ok);
    kinematics_current = false;
  }
  const V mean = total / bc(static_cast<double>(s.frames));
  SYNERGY_LANES out[i] = failed[i] ? std::numeric_limits<double>::infinity() : mean[i];
}

#undef SYNERGY_LANES

}  // namespace
}  // namespace synergy::batch_detail::SYNERGY_BATCH_NS
