#include "plumb/models/gyro_model.hpp"

#include <algorithm>
#include <cmath>

#include "plumb/core/linalg.hpp"

namespace plumb::models {

GyroModel::Decomposition GyroModel::decompose() const {
  // M = Rot·K with K = T_g·S_g lower triangular  <=>  MᵀM = KᵀK, which fixes K (with a
  // positive diagonal).
  const Eigen::Matrix3d A = matrix.transpose() * matrix;
  const Eigen::Matrix3d K = lower_triangular_root(A);
  Decomposition d;
  d.scale = K.diagonal();
  const Eigen::Matrix3d T = K * d.scale.cwiseInverse().asDiagonal();
  d.nonorthogonality << T(1, 0), T(2, 0), T(2, 1);
  d.rotation = matrix * K.inverse();
  if (d.rotation.determinant() < 0) {
    // A reflected triad (an axis wired backwards): keep Rot proper, F = diag(1,1,-1):
    // Rot·T·S = (Rot·F)·(F·T·F)·(F·S).
    d.rotation.col(2) *= -1.0;
    d.nonorthogonality[1] *= -1.0;
    d.nonorthogonality[2] *= -1.0;
    d.scale[2] *= -1.0;
  }
  // Rot = Rz(yaw)·Ry(pitch)·Rx(roll).
  const Eigen::Matrix3d& R = d.rotation;
  d.euler_zyx_rad << std::atan2(R(1, 0), R(0, 0)), std::asin(-std::clamp(R(2, 0), -1.0, 1.0)),
      std::atan2(R(2, 1), R(2, 2));
  return d;
}

}  // namespace plumb::models
