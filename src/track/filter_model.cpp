#include "plumb/track/filter_model.hpp"

#include <cmath>

#include "plumb/core/rotation.hpp"

namespace plumb::track {
namespace {

// dq/dt = ½·q ⊗ (0, w), q = (w, x, y, z): the gyroscope fit's derivative.
Eigen::Vector4d qdot(const Eigen::Vector4d& q, const Eigen::Vector3d& w) {
  return {-0.5 * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2]),
          0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]),
          0.5 * (q[0] * w[1] - q[1] * w[2] + q[3] * w[0]),
          0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])};
}

}  // namespace

NominalState inject(const NominalState& x, const StateVector& dx) {
  NominalState y = x;
  y.q_w_b = (exp_so3_quaternion(dx.segment<3>(kTheta)) * x.q_w_b).normalized();
  y.gyro_bias += dx.segment<3>(kGyroBias);
  y.accel_bias += dx.segment<3>(kAccelBias);
  y.mag_offset += dx.segment<3>(kMagOffset);
  y.field_norm += dx[kFieldNorm];
  y.field_dip_rad += dx[kFieldDip];
  return y;
}

Eigen::Quaterniond rk4_step(const Eigen::Quaterniond& q, const Eigen::Vector3d& w0,
                            const Eigen::Vector3d& wm, const Eigen::Vector3d& w1, double h_s) {
  const Eigen::Vector4d q0(q.w(), q.x(), q.y(), q.z());
  const Eigen::Vector4d k1 = qdot(q0, w0);
  const Eigen::Vector4d k2 = qdot(q0 + 0.5 * h_s * k1, wm);
  const Eigen::Vector4d k3 = qdot(q0 + 0.5 * h_s * k2, wm);
  const Eigen::Vector4d k4 = qdot(q0 + h_s * k3, w1);
  const Eigen::Vector4d q1 = (q0 + h_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)).normalized();
  return {q1[0], q1[1], q1[2], q1[3]};
}

Eigen::Matrix3d theta_gyro_bias_jacobian(const Eigen::Quaterniond& q_end, const Eigen::Vector3d& w,
                                         double h_s) {
  // R' = R·Exp((ω̂ − δb)·h) ≈ R·Exp(ω̂h)·Exp(−J_r(ω̂h)·δb·h) = Exp(−R'·J_r·δb·h)·R'.
  return -(q_end.toRotationMatrix() * right_jacobian_so3(w * h_s)) * h_s;
}

Eigen::Vector3d predict_accel(const NominalState& x, double gravity_mps2,
                              Eigen::Matrix<double, 3, kStateSize>* H) {
  const Eigen::Matrix3d Rt = x.q_w_b.toRotationMatrix().transpose();
  const Eigen::Vector3d g_w(0, 0, gravity_mps2);
  if (H) {
    // (Exp(δθ)·R)ᵀ·g = Rᵀ·(I − [δθ]×)·g = Rᵀ·g + Rᵀ·[g]×·δθ.
    H->setZero();
    H->block<3, 3>(0, kTheta) = Rt * skew(g_w);
    H->block<3, 3>(0, kAccelBias).setIdentity();
  }
  return Rt * g_w + x.accel_bias;
}

Eigen::Vector3d predict_zero_rate(const NominalState& x, Eigen::Matrix<double, 3, kStateSize>* H) {
  if (H) {
    H->setZero();
    H->block<3, 3>(0, kGyroBias).setIdentity();
  }
  return x.gyro_bias;
}

Eigen::Vector3d world_field(double norm, double dip_rad) {
  return norm * Eigen::Vector3d(std::cos(dip_rad), 0.0, -std::sin(dip_rad));
}

Eigen::Vector3d predict_mag(const NominalState& x, Eigen::Matrix<double, 3, kStateSize>* H) {
  const Eigen::Matrix3d Rt = x.q_w_b.toRotationMatrix().transpose();
  const Eigen::Vector3d m_w = world_field(x.field_norm, x.field_dip_rad);
  if (H) {
    H->setZero();
    H->block<3, 3>(0, kTheta) = Rt * skew(m_w);
    H->block<3, 3>(0, kMagOffset).setIdentity();
    H->col(kFieldNorm) = Rt * world_field(1.0, x.field_dip_rad);
    H->col(kFieldDip) = Rt * (x.field_norm * Eigen::Vector3d(-std::sin(x.field_dip_rad), 0.0,
                                                             -std::cos(x.field_dip_rad)));
  }
  return Rt * m_w + x.mag_offset;
}

}  // namespace plumb::track
