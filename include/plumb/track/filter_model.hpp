#pragma once
/// @file
/// The error-state Kalman filter's models, as free functions so each analytic Jacobian can be
/// checked against central differences (tests/track/filter_model_test.cpp). The method and the
/// derivations: docs/track.md.
///
/// Frames: R_w_b maps body (calibrated accelerometer frame) vectors into the world frame,
/// world z up (gravity's specific force reads +g on an axis pointing up), world x towards
/// magnetic north when a magnetometer gives the heading. Units: SI throughout (rad/s, m/s²);
/// the magnetometer in the calibration's field units.
///
/// Error state (left, world-frame orientation error): R_w_b = Exp(δθ)·R̂_w_b, b = b̂ + δb,
///
///     index  0..2   δθ     orientation error about the world axes [rad]
///            3..5   δb_g   gyroscope bias on the calibrated side [rad/s]
///            6..8   δb_a   accelerometer bias on the calibrated side [m/s²]
///            9..11  δh     magnetometer offset on the calibrated side [field units]
///            12     δ|m|   local field norm [field units]
///            13     δdip   local field inclination, positive down [rad]
///
/// The measurements (calibrated side, n white noise):
///
///     gyroscope      w = ω + b_g + n_g                     (propagation)
///     accelerometer  a = R_w_bᵀ·g_w + b_a + n_a            g_w = (0, 0, g)
///     zero rate      w = b_g + n_g                          (while still)
///     magnetometer   m = R_w_bᵀ·m_w + h + n_m               m_w = |m|·(cos dip, 0, −sin dip)

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace plumb::track {

/// Size of the error state (with the magnetometer's states; they stay frozen without one).
inline constexpr int kStateSize = 14;
using StateVector = Eigen::Matrix<double, kStateSize, 1>;
using StateMatrix = Eigen::Matrix<double, kStateSize, kStateSize>;
/// Indices of the error state's blocks.
inline constexpr int kTheta = 0, kGyroBias = 3, kAccelBias = 6, kMagOffset = 9, kFieldNorm = 12,
                     kFieldDip = 13;

/// The nominal state.
struct NominalState {
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();  ///< R_w_b
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();        ///< b_g [rad/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();       ///< b_a [m/s²]
  Eigen::Vector3d mag_offset = Eigen::Vector3d::Zero();       ///< h [field units]
  double field_norm = 1.0;                                    ///< |m_w| [field units]
  double field_dip_rad = 0.0;                                 ///< dip, positive down [rad]
};

/// The nominal state moved by an error δx (the filter's injection): q ← Exp(δθ)·q, the rest
/// added.
NominalState inject(const NominalState& x, const StateVector& dx);

/// One RK4 step of dq/dt = ½·q ⊗ (0, ω) over `h_s` with the body rates (bias removed) at the
/// start, midpoint and end, renormalised: the integration of the gyroscope fit
/// (src/calib/gyro_calibrator.cpp).
Eigen::Quaterniond rk4_step(const Eigen::Quaterniond& q, const Eigen::Vector3d& w0,
                            const Eigen::Vector3d& wm, const Eigen::Vector3d& w1, double h_s);

/// The orientation error's sensitivity to the gyroscope bias over one step, from the step's end
/// orientation R̂_w_b(k+1) and its mean body rate ω̄ (bias removed): ∂δθ_{k+1}/∂δb_g =
/// −R̂_w_b(k+1)·J_r(ω̄·h)·h. The transition over a block multiplies out to F = I except the
/// (δθ, δb_g) block, the sum of these.
Eigen::Matrix3d theta_gyro_bias_jacobian(const Eigen::Quaterniond& q_end, const Eigen::Vector3d& w,
                                         double h_s);

/// Predicted accelerometer reading R_w_bᵀ·g_w + b_a [m/s²], and its Jacobian with respect to
/// the error state (3×kStateSize) when `H` is given.
Eigen::Vector3d predict_accel(const NominalState& x, double gravity_mps2,
                              Eigen::Matrix<double, 3, kStateSize>* H = nullptr);

/// Predicted gyroscope reading while still (the zero-rate update): b_g [rad/s], and its Jacobian.
Eigen::Vector3d predict_zero_rate(const NominalState& x,
                                  Eigen::Matrix<double, 3, kStateSize>* H = nullptr);

/// Predicted calibrated magnetometer reading R_w_bᵀ·m_w + h, and its Jacobian.
Eigen::Vector3d predict_mag(const NominalState& x,
                            Eigen::Matrix<double, 3, kStateSize>* H = nullptr);

/// The world field m_w = |m|·(cos dip, 0, −sin dip).
Eigen::Vector3d world_field(double norm, double dip_rad);

}  // namespace plumb::track
