#pragma once
// Points moved to their centroid and divided by their RMS spread: the closed-form quadric
// fits (core/geometry.cpp, calib/ellipsoid_fit.cpp) are solved in these coordinates and
// mapped back, which keeps raw counts with large offsets well conditioned.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "plumb/core/geometry.hpp"

namespace plumb::detail {

struct PointNormaliser {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double scale = 1.0;
  explicit PointNormaliser(const std::vector<Eigen::Vector3d>& p) {
    for (const auto& x : p) mean += x;
    mean /= static_cast<double>(p.size());
    double ss = 0;
    for (const auto& x : p) ss += (x - mean).squaredNorm();
    scale = std::sqrt(ss / static_cast<double>(p.size()));
    if (!(scale > 0)) scale = 1.0;
  }
  [[nodiscard]] Eigen::Vector3d to(const Eigen::Vector3d& x) const { return (x - mean) / scale; }
  // An ellipsoid in normalised coordinates back in the original ones.
  [[nodiscard]] Ellipsoid back(const Ellipsoid& e) const {
    return {mean + scale * e.center, e.shape / (scale * scale)};
  }
};

}  // namespace plumb::detail
