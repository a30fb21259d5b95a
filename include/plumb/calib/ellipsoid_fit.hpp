#pragma once
/// @file
/// Closed-form quadric fits used to start the nonlinear calibrations: a general algebraic
/// ellipsoid fit, an axis-aligned one and an ellipsoid-specific fit, each on points
/// normalised for conditioning (raw counts near 32768 are fine).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "plumb/core/geometry.hpp"

namespace plumb::calib {

// The surface they return, plumb::Ellipsoid, and the sphere fit are in core/geometry.hpp:
// detect/ and report/ use the sphere fit too, and calib/ builds on detect/.

/// Least-squares fit of the general quadric x²·A + ... + 2·x·G + ... = 1 (9 unknowns, so at
/// least 9 points). std::nullopt when the points do not define an ellipsoid.
std::optional<Ellipsoid> fit_ellipsoid_general(const std::vector<Eigen::Vector3d>& points);
/// Axis-aligned ellipsoid (6 unknowns): shape diagonal.
std::optional<Ellipsoid> fit_ellipsoid_axis_aligned(const std::vector<Eigen::Vector3d>& points);

/// Ellipsoid-specific algebraic fit (Q. Li and J. G. Griffiths, "Least squares ellipsoid
/// specific fitting", GMAP 2004): minimises |D·v|² over the 10 quadric coefficients
/// v = (a, b, c, f, g, h, p, q, r, d) of ax² + by² + cz² + 2fyz + 2gxz + 2hxy + 2px + 2qy +
/// 2rz + d = 0 under the constraint k·J − I² = 1, I = a + b + c,
/// J = ab + bc + ca − f² − g² − h². With k = 4 the result is always an ellipsoid (the
/// constraint is sufficient when the shortest radius is at least half the longest); for
/// longer ellipsoids the paper's bisection on k is run and the largest k whose fit is still
/// an ellipsoid wins, so the result is always an ellipsoid and close to the unconstrained
/// fit. Points are normalised first (centroid, RMS spread), so raw counts whose offset is
/// many times the radius are fine. std::nullopt only for fewer than 10 points or
/// degenerate (e.g. all equal) input.
std::optional<Ellipsoid> fit_ellipsoid_specific(const std::vector<Eigen::Vector3d>& points);

}  // namespace plumb::calib
