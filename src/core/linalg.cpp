#include "plumb/core/linalg.hpp"

#include <Eigen/Cholesky>

namespace plumb {

Eigen::Matrix3d lower_triangular_root(const Eigen::Matrix3d& A) {
  // With P the reversal permutation, P·A·P = L·Lᵀ (Cholesky) gives K = P·Lᵀ·P, lower
  // triangular, and KᵀK = P·L·P·P·Lᵀ·P = A.
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  P(0, 2) = P(1, 1) = P(2, 0) = 1.0;
  const Eigen::Matrix3d L = (P * A * P).llt().matrixL();
  return P * L.transpose() * P;
}

}  // namespace plumb
