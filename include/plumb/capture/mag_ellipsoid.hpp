#pragma once
/// @file
/// The ellipsoid a magnetometer's raw readings lie on, as a page draws it over them: the
/// calibration's own fit (calib::fit_mag, unit field, no alignment) on the thinned cloud
/// (mag_cloud.hpp), its centre (the hard iron), its semi-axes, how far the points lie off it,
/// and its outline in each of the three coordinate projections. The tracker refits as the
/// cloud grows, by a fixed ratio of readings, so a long recording costs a few dozen fits.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "plumb/capture/mag_cloud.hpp"

namespace plumb::capture {

/// The projections a page draws, as pairs of axes: x–y, x–z, y–z.
inline constexpr std::array<std::array<int, 2>, 3> kMagProjections{{{0, 1}, {0, 2}, {1, 2}}};

struct MagEllipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< the hard iron h [raw]
  /// A (symmetric): A·(m − h) lies on the unit sphere [1/raw]; the fit's model matrix.
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();  ///< AᵀA: (m − h)ᵀ·shape·(m − h) = 1
  Eigen::Vector3d radii = Eigen::Vector3d::Zero();      ///< semi-axes, longest first [raw]
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();      ///< column k: radii[k]'s direction
  Eigen::Vector3d center_sigma = Eigen::Vector3d::Zero();  ///< 1-sigma of h [raw]
  Eigen::Matrix3d matrix_sigma = Eigen::Matrix3d::Zero();  ///< 1-sigma of A [1/raw]
  double rmse_percent = 0.0;  ///< RMS of |A·(m − h)| − 1 over the points [% of the radius]
  std::size_t points = 0;     ///< points fitted [1]
  /// The boundary of its shadow on each of kMagProjections, kMagOutlinePoints points [raw].
  std::array<std::vector<Eigen::Vector2d>, 3> outlines;
};

inline constexpr int kMagOutlinePoints = 72;

/// calib::fit_mag on `points` (unit field, default options) as a MagEllipsoid. Throws
/// DataError as fit_mag does (too few points, points in a plane, a parameter unpinned).
MagEllipsoid fit_mag_ellipsoid(const std::vector<Eigen::Vector3d>& points);

/// The boundary of the shadow of the ellipsoid (m − centre)ᵀ·shape·(m − centre) = 1 on the
/// plane of axes `a`, `b`: `n` points, evenly in angle about the shadow's centre [raw].
std::vector<Eigen::Vector2d> projected_outline(const Eigen::Vector3d& center,
                                               const Eigen::Matrix3d& shape, int a, int b,
                                               int n = kMagOutlinePoints);

/// The ellipsoid of a growing cloud, refitted each time the readings seen have grown by
/// `growth` since the last attempt.
class MagEllipsoidTracker {
 public:
  explicit MagEllipsoidTracker(double growth = 1.25);
  /// Refits on `cloud` when due, or whenever `force` and the cloud has changed.
  void update(const MagCloud& cloud, bool force = false);
  [[nodiscard]] const std::optional<MagEllipsoid>& ellipsoid() const { return ellipsoid_; }
  /// Why the last attempt found none (the DataError's text), or empty.
  [[nodiscard]] const std::string& message() const { return message_; }
  /// The readings seen at the last attempt (0 before the first).
  [[nodiscard]] std::size_t tried_at() const { return tried_at_; }

 private:
  double growth_;
  std::size_t tried_at_ = 0;  // readings seen at the last attempt
  std::optional<MagEllipsoid> ellipsoid_;
  std::string message_;
};

}  // namespace plumb::capture
