#pragma once
/// @file
/// Rotations as plumb uses them: the exponential and logarithm of SO(3) (a rotation vector φ,
/// |φ| the angle in radians about φ/|φ|), the skew matrix, and the right Jacobian. Frames are
/// written into names: R_a_b maps vectors of frame b into frame a.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace plumb {

/// [v]×, the matrix with [v]×·w = v × w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// Exp(φ) as a rotation matrix.
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi);
/// Exp(φ) as a unit quaternion.
Eigen::Quaterniond exp_so3_quaternion(const Eigen::Vector3d& phi);
/// Log(q): the rotation vector of `q` with angle in [−π, π] (the shorter way round).
Eigen::Vector3d log_so3(const Eigen::Quaterniond& q);

/// The right Jacobian of SO(3): Exp(φ + δ) ≈ Exp(φ)·Exp(J_r(φ)·δ), J_r(φ) = ∫₀¹ Exp(−uφ) du.
Eigen::Matrix3d right_jacobian_so3(const Eigen::Vector3d& phi);

}  // namespace plumb
