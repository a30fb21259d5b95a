#include "plumb/calib/motion_integration.hpp"

#include <array>
#include <cmath>
#include <utility>

#include "plumb/core/error.hpp"

namespace plumb::calib {
namespace {

// Lagrange cubic through (t[i], x[i]) for i in idx, at time tm: each weight one quotient of
// products (four divisions, not twelve).
Eigen::Vector3d cubic_at(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& x,
                         const std::array<std::size_t, 4>& idx, double tm) {
  const double t0 = t[idx[0]], t1 = t[idx[1]], t2 = t[idx[2]], t3 = t[idx[3]];
  const double d0 = tm - t0, d1 = tm - t1, d2 = tm - t2, d3 = tm - t3;
  const double l0 = (d1 * d2 * d3) / ((t0 - t1) * (t0 - t2) * (t0 - t3));
  const double l1 = (d0 * d2 * d3) / ((t1 - t0) * (t1 - t2) * (t1 - t3));
  const double l2 = (d0 * d1 * d3) / ((t2 - t0) * (t2 - t1) * (t2 - t3));
  const double l3 = (d0 * d1 * d2) / ((t3 - t0) * (t3 - t1) * (t3 - t2));
  return l0 * x[idx[0]] + l1 * x[idx[1]] + l2 * x[idx[2]] + l3 * x[idx[3]];
}

// Steps turn by far less than 0.5 rad (that is 2900 deg/s at 100 Hz): there the functions of
// the angle below are their Taylor series in θ², to double precision, with no sqrt or trig
// (and no division: Horner's rule on coefficients fixed at compile time).
constexpr double kSeriesLimit = 0.25;  // θ²
constexpr int kTerms = 7;

// Σ_n (−1)ⁿ·xⁿ/(2n + first)!, n < kTerms, by Horner's rule.
template <int first>
struct AlternatingSeries {
  double c[kTerms];
  constexpr AlternatingSeries() : c() {
    double f = 1;
    for (int k = 2; k <= first; ++k) f *= k;
    for (int n = 0; n < kTerms; ++n) {
      c[n] = (n % 2 ? -1.0 : 1.0) / f;
      f *= (2 * n + first + 1) * (2 * n + first + 2);
    }
  }
  [[nodiscard]] constexpr double operator()(double x) const {
    double v = c[kTerms - 1];
    for (int n = kTerms - 2; n >= 0; --n) v = c[n] + x * v;
    return v;
  }
};
constexpr AlternatingSeries<0> kCos;            // cos √x
constexpr AlternatingSeries<1> kSinc;           // sin √x / √x
constexpr AlternatingSeries<2> kOneMinusCos;    // (1 − cos √x)/x
constexpr AlternatingSeries<3> kThetaMinusSin;  // (√x − sin √x)/x^(3/2)

// Exp(φ) as a unit quaternion (w, x, y, z) = (cos θ/2, sin(θ/2)/θ · φ).
[[gnu::always_inline]] inline void exp_quaternion(const Eigen::Vector3d& phi, double q[4]) {
  const double s = phi.squaredNorm();
  double c, sinc_half;  // cos(θ/2), sin(θ/2)/θ
  if (s < kSeriesLimit) {
    const double y = 0.25 * s;  // (θ/2)²
    c = kCos(y);
    sinc_half = 0.5 * kSinc(y);
  } else {
    const double th = std::sqrt(s);
    c = std::cos(0.5 * th);
    sinc_half = std::sin(0.5 * th) / th;
  }
  q[0] = c;
  q[1] = sinc_half * phi[0];
  q[2] = sinc_half * phi[1];
  q[3] = sinc_half * phi[2];
}

// q ← q ⊗ d.
[[gnu::always_inline]] inline void multiply_right(double q[4], const double d[4]) {
  const double w = q[0] * d[0] - q[1] * d[1] - q[2] * d[2] - q[3] * d[3];
  const double x = q[0] * d[1] + q[1] * d[0] + q[2] * d[3] - q[3] * d[2];
  const double y = q[0] * d[2] - q[1] * d[3] + q[2] * d[0] + q[3] * d[1];
  const double z = q[0] * d[3] + q[1] * d[2] - q[2] * d[1] + q[3] * d[0];
  q[0] = w;
  q[1] = x;
  q[2] = y;
  q[3] = z;
}

[[gnu::always_inline]] inline Eigen::Matrix3d rotation_of(const double q[4]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return S;
}

// The coefficients of SO(3)'s right Jacobian, Jr(φ) = I − a·[φ]× + b·[φ]×²
// (Exp(φ + δ) ≈ Exp(φ)·Exp(Jr(φ)·δ)), at s = θ²: a = (1 − cos θ)/θ², b = (θ − sin θ)/θ³.
[[gnu::always_inline]] inline std::pair<double, double> jr_coefficients(double s) {
  if (s < kSeriesLimit) return {kOneMinusCos(s), kThetaMinusSin(s)};
  const double th = std::sqrt(s);
  return {(1 - std::cos(th)) / s, (th - std::sin(th)) / (s * th)};
}

[[gnu::always_inline]] inline Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi) {
  const double s = phi.squaredNorm();
  const auto [a, b] = jr_coefficients(s);
  // [φ]×² = φ·φᵀ − θ²·I
  return (1 - b * s) * Eigen::Matrix3d::Identity() - a * skew(phi) + b * phi * phi.transpose();
}

// Jr(φ)·v without forming Jr: v − a·φ × v + b·φ × (φ × v).
[[gnu::always_inline]] inline Eigen::Vector3d right_jacobian_times(const Eigen::Vector3d& phi,
                                                                   const Eigen::Vector3d& v) {
  const auto [a, b] = jr_coefficients(phi.squaredNorm());
  const Eigen::Vector3d pv = phi.cross(v);
  return v - a * pv + b * phi.cross(pv);
}

// One step's rotation vector: h·M·(ū − b) + h²/12·(ω₀ × ω₁), the fourth-order Magnus step.
[[gnu::always_inline]] inline Eigen::Vector3d step_rotation(double h, const Eigen::Matrix3d& M,
                                                            const Eigen::Vector3d& u_mean,
                                                            const Eigen::Vector3d& om0,
                                                            const Eigen::Vector3d& om1) {
  return h * (M * u_mean) + (h * h / 12.0) * om0.cross(om1);
}

}  // namespace

namespace {

// Two sample intervals make one step when together they last at most this long and neither is
// more than half as long again as the other: the step then turns by under 0.1 rad at 4 rad/s,
// where the fourth-order step's error (of order (h·ω)⁵) stays near 1e-8 rad over a motion. The
// pair's mean rate is that of its two intervals (each interval's Simpson mean as when alone), so
// ∫ raw rate dt is the same either way: only the coning term sees the coarser step.
constexpr double kPairMaxS = 0.025;
constexpr double kPairMaxRatio = 1.5;

bool pairs(double h1, double h2) {
  return h1 > 0 && h2 > 0 && h1 + h2 <= kPairMaxS && h1 <= kPairMaxRatio * h2 &&
         h2 <= kPairMaxRatio * h1;
}

}  // namespace

MotionRates motion_rates(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& w,
                         std::size_t begin, std::size_t end) {
  PLUMB_ENSURE(begin <= end && end < t.size() && t.size() == w.size(),
               "motion_rates: range out of the samples");
  MotionRates m;
  const std::size_t n = t.size();
  m.h.reserve(end - begin);
  m.w_mean.reserve(end - begin);
  m.w.reserve(end - begin + 1);
  m.w.push_back(w[begin]);
  // The Simpson mean over sample interval k, its midpoint from the cubic through the four
  // nearest samples.
  auto interval_mean = [&](std::size_t k) {
    const double h = t[k + 1] - t[k];
    const Eigen::Vector3d mid = (k >= 1 && k + 2 < n)
                                    ? cubic_at(t, w, {k - 1, k, k + 1, k + 2}, t[k] + 0.5 * h)
                                    : Eigen::Vector3d(0.5 * (w[k] + w[k + 1]));
    return Eigen::Vector3d((w[k] + 4.0 * mid + w[k + 1]) / 6.0);
  };
  for (std::size_t k = begin; k < end;) {
    const double h1 = t[k + 1] - t[k];
    const bool pair = k + 2 <= end && pairs(h1, t[k + 2] - t[k + 1]);
    const double h = pair ? t[k + 2] - t[k] : h1;
    const Eigen::Vector3d sum =
        pair ? Eigen::Vector3d(h1 * interval_mean(k) + (t[k + 2] - t[k + 1]) * interval_mean(k + 1))
             : Eigen::Vector3d(h1 * interval_mean(k));
    k += pair ? 2 : 1;
    m.h.push_back(h);
    m.w_mean.push_back(sum / h);
    m.w.push_back(w[k]);
    m.w_integral += sum;
    m.duration_s += h;
  }
  return m;
}

Eigen::Quaterniond integrate_motion(const MotionRates& m, const Eigen::Matrix3d& M,
                                    const Eigen::Vector3d& b) {
  double q[4] = {1, 0, 0, 0}, d[4];
  Eigen::Vector3d om0 = M * (m.w[0] - b);
  for (std::size_t k = 0; k < m.steps(); ++k) {
    const Eigen::Vector3d om1 = M * (m.w[k + 1] - b);
    exp_quaternion(step_rotation(m.h[k], M, m.w_mean[k] - b, om0, om1), d);
    multiply_right(q, d);
    om0 = om1;
  }
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

MotionTurn integrate_motion_along(const MotionRates& m, const Eigen::Matrix3d& M,
                                  const Eigen::Vector3d& b, const Eigen::Matrix3d& dM) {
  double q[4] = {1, 0, 0, 0}, d[4];
  Eigen::Vector3d u0 = m.w[0] - b, om0 = M * u0, dom0 = dM * u0, sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < m.steps(); ++k) {
    const double h = m.h[k], c = h * h / 12.0;
    const Eigen::Vector3d u1 = m.w[k + 1] - b, om1 = M * u1, dom1 = dM * u1;
    const Eigen::Vector3d phi = step_rotation(m.h[k], M, m.w_mean[k] - b, om0, om1);
    const Eigen::Vector3d dphi =
        h * (dM * (m.w_mean[k] - b)) + c * (dom0.cross(om1) + om0.cross(dom1));
    exp_quaternion(phi, d);
    multiply_right(q, d);
    const Eigen::Quaterniond qk(q[0], q[1], q[2], q[3]);
    sum += qk * right_jacobian_times(phi, dphi);
    u0 = u1;
    om0 = om1;
    dom0 = dom1;
  }
  MotionTurn out;
  out.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  out.turn = out.q.conjugate() * sum;
  return out;
}

// A perturbation δφ_k of step k's rotation vector turns the end rotation R = C_N by
// R⁻¹·C_k·Jr(φ_k)·δφ_k (C_k the rotation after step k), so the end's derivatives are R⁻¹ times
// the sum over the steps of C_k·Jr(φ_k)·∂φ_k, gathered in one forward pass.
MotionRotation integrate_motion_with_jacobian(const MotionRates& m, const Eigen::Matrix3d& M,
                                              const Eigen::Vector3d& b, bool bias_too) {
  MotionRotation out;
  double q[4] = {1, 0, 0, 0}, d[4];
  // sum_M(3c + i, r): row i of the rotation's derivative in M(r, c), before Rᵀ.
  Eigen::Matrix<double, 9, 3> sum_M = Eigen::Matrix<double, 9, 3>::Zero();
  Eigen::Matrix3d sum_b = Eigen::Matrix3d::Zero();
  Eigen::Vector3d u0 = m.w[0] - b, om0 = M * u0;
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < m.steps(); ++k) {
    const double h = m.h[k], c = h * h / 12.0;
    const Eigen::Vector3d u1 = m.w[k + 1] - b, ub = m.w_mean[k] - b, om1 = M * u1;
    const Eigen::Vector3d phi = step_rotation(h, M, ub, om0, om1);
    exp_quaternion(phi, d);
    multiply_right(q, d);
    C = rotation_of(q);
    Eigen::Matrix3d G;
    G.noalias() = C * right_jacobian(phi);
    // ∂φ/∂M(r,c) = (h·ū_c·I + c·[z_c]×)·e_r with z_c = u1_c·ω₀ − u0_c·ω₁ (the coning term's
    // share), so column block c of the sum gains G·(h·ū_c·I + c·[z_c]×).
    for (int col = 0; col < 3; ++col) {
      const Eigen::Vector3d z = c * (u1[col] * om0 - u0[col] * om1);
      sum_M.middleRows<3>(3 * col).noalias() +=
          G * (h * ub[col] * Eigen::Matrix3d::Identity() + skew(z));
    }
    // ∂φ/∂b = (−h·I + c·[ω₁ − ω₀]×)·M
    if (bias_too) sum_b.noalias() += G * (-h * Eigen::Matrix3d::Identity() + skew(c * (om1 - om0)));
    u0 = u1;
    om0 = om1;
  }
  out.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col)
      out.d_M.col(3 * r + col) = C.transpose() * sum_M.block<3, 1>(3 * col, r);
  out.d_b = C.transpose() * sum_b * M;
  return out;
}

// With R turned by q ⊗ Exp(δθ), Rᵀ·g_from moves by [Rᵀ·g_from]×·δθ: the residual's Jacobian
// is −[p]× times the rotation's.
void gravity_residual(const MotionRates& m, const double* M9, const double* b,
                      const Eigen::Vector3d& g_from, const Eigen::Vector3d& g_to, double* r,
                      double* J_M, double* J_b) {
  const Eigen::Matrix3d M = matrix_of(M9);
  const Eigen::Map<const Eigen::Vector3d> bias(b);
  Eigen::Map<Eigen::Vector3d> res(r);
  if (!J_M && !J_b) {
    res = g_to - integrate_motion(m, M, bias).conjugate() * g_from;
    return;
  }
  const MotionRotation rot = integrate_motion_with_jacobian(m, M, bias, J_b != nullptr);
  const Eigen::Vector3d p = rot.q.conjugate() * g_from;
  res = g_to - p;
  const Eigen::Matrix3d minus_skew = -skew(p);
  if (J_M) {
    Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> jm(J_M);
    jm = minus_skew * rot.d_M;
  }
  if (J_b) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jb(J_b);
    jb = minus_skew * rot.d_b;
  }
}

}  // namespace plumb::calib
