#pragma once
/// @file
/// Geometry of points on a sphere, for every stage that needs it: the sphere through a set of
/// points (still poses merged by direction, raw counts centred before a fit, the "before"
/// figure of a report) and a near-uniform grid of directions (coverage of the sphere).

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace plumb {

/// The surface (x − center)ᵀ · shape · (x − center) = 1; shape symmetric positive definite.
/// A sphere of radius r is shape = I / r².
struct Ellipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();     ///< [units of the points]
  Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();  ///< [1 / units of the points²]
};

/// Least-squares sphere through the points (4 unknowns, so at least 4 points), solved on the
/// points moved to their centroid and scaled by their spread, so raw counts near 32768 are
/// fine: shape = I / r². std::nullopt when the points define no sphere.
std::optional<Ellipsoid> fit_sphere(const std::vector<Eigen::Vector3d>& points);

/// Unit vectors of the icosahedron subdivided `subdivisions` times (12, 42, 162, ...).
std::vector<Eigen::Vector3d> icosphere(int subdivisions);

}  // namespace plumb
