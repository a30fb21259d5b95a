#pragma once
/// @file
/// Closed-form quadric fits used to start the nonlinear calibrations: a general algebraic
/// ellipsoid fit, an axis-aligned one and a sphere fit, each on points normalised for
/// conditioning (raw counts near 32768 are fine).

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace plumb::calib {

/// The surface (x − center)ᵀ · shape · (x − center) = 1; shape symmetric positive definite.
struct Ellipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();
};

/// Least-squares fit of the general quadric x²·A + ... + 2·x·G + ... = 1 (9 unknowns, so at
/// least 9 points). std::nullopt when the points do not define an ellipsoid.
std::optional<Ellipsoid> fit_ellipsoid_general(const std::vector<Eigen::Vector3d>& points);
/// Axis-aligned ellipsoid (6 unknowns): shape diagonal.
std::optional<Ellipsoid> fit_ellipsoid_axis_aligned(const std::vector<Eigen::Vector3d>& points);
/// Sphere (4 unknowns): shape = I / r².
std::optional<Ellipsoid> fit_sphere(const std::vector<Eigen::Vector3d>& points);

}  // namespace plumb::calib
