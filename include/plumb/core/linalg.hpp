#pragma once
/// @file
/// Small linear-algebra helpers shared by the models and the calibrators.

#include <Eigen/Core>

namespace plumb {

/// K lower triangular with a positive diagonal and KᵀK = A, for A symmetric positive
/// definite. It is the factor that maps the ellipsoid (x−c)ᵀA(x−c) = 1 onto the unit sphere
/// while keeping the sensor's x axis and x–y plane (the accelerometer's T·S structure).
Eigen::Matrix3d lower_triangular_root(const Eigen::Matrix3d& A);

}  // namespace plumb
