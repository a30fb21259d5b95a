#pragma once
// The rotation a gyroscope's rates turn through over one motion, under a linear model
// ω = M·(raw − b), and its derivatives in M and b: what the gyroscope fit evaluates thousands
// of times. A fourth-order Magnus step per sample interval, or per two of them where they are
// short (docs/gyro_fit.md): the rotation vector of a step is h·M·(ū − b) + h²/12·(ω₀ × ω₁), ū
// the Simpson mean of the raw rate over the step (each interval's midpoint from a cubic through
// the four nearest samples), ω₀, ω₁ the calibrated rates at its ends. The step's rotation vector is
// linear in the rates but for the small coning term, so the Jacobian is a sum over the steps in one
// forward pass, in doubles.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace plumb::calib {

/// The raw rates of one motion, ready for integration.
struct MotionRates {
  std::vector<double> h;                ///< step lengths [s]
  std::vector<Eigen::Vector3d> w;       ///< raw rate at the step ends (h.size() + 1 of them)
  std::vector<Eigen::Vector3d> w_mean;  ///< Simpson mean of the raw rate over each step
  Eigen::Vector3d w_integral = Eigen::Vector3d::Zero();  ///< ∫ raw rate dt [raw·s]
  double duration_s = 0.0;

  [[nodiscard]] std::size_t steps() const { return h.size(); }
};

/// The rates from the timestamps `t` and raw rates `w` of samples [begin, end] (both included):
/// steps of two sample intervals where both are short and alike (together at most 25 ms), of
/// one elsewhere; each interval's midpoint rate from the Lagrange cubic through the four
/// nearest samples at their real times (the mean of the ends where the log has no neighbour).
/// `begin <= end < t.size()`.
MotionRates motion_rates(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& w,
                         std::size_t begin, std::size_t end);

/// The rotation q (body frame at the end in the frame at the start: dq/dt = ½·q ⊗ (0, ω)).
Eigen::Quaterniond integrate_motion(const MotionRates& m, const Eigen::Matrix3d& M,
                                    const Eigen::Vector3d& b);

/// The rotation and its derivatives as a right perturbation q ⊗ Exp(δθ): δθ = d_M·δM9 + d_b·δb
/// (d_b left zero unless `bias_too`: a fit that holds the bias saves a sixth of the work).
struct MotionRotation {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 3, 9> d_M = Eigen::Matrix<double, 3, 9>::Zero();
  Eigen::Matrix3d d_b = Eigen::Matrix3d::Zero();
};
MotionRotation integrate_motion_with_jacobian(const MotionRates& m, const Eigen::Matrix3d& M,
                                              const Eigen::Vector3d& b, bool bias_too = true);

/// The rotation and its derivative along one direction dM of M (b held): δθ = turn·ε for
/// M + ε·dM. A third of the full Jacobian's cost: what a one-parameter search needs.
struct MotionTurn {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d turn = Eigen::Vector3d::Zero();
};
MotionTurn integrate_motion_along(const MotionRates& m, const Eigen::Matrix3d& M,
                                  const Eigen::Vector3d& b, const Eigen::Matrix3d& dM);

/// The gyroscope fit's residual of one motion: gravity where it ends against gravity where it
/// began carried through the integrated rotation, r = g_to − Rᵀ·g_from (unit directions in the
/// accelerometer frame). With J_M (3×9) and J_b (3×3) not null, its Jacobians in M9 and b,
/// row-major (Ceres's layout).
void gravity_residual(const MotionRates& m, const double* M9, const double* b,
                      const Eigen::Vector3d& g_from, const Eigen::Vector3d& g_to, double* r,
                      double* J_M = nullptr, double* J_b = nullptr);

/// M from its 9 row-major numbers (M(r, c) = M9[3r + c], rad/s per raw unit), the layout
/// of M9 and of the Jacobians' columns above.
inline Eigen::Matrix3d matrix_of(const double* M9) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(M9);
}

}  // namespace plumb::calib
