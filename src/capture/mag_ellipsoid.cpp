#include "plumb/capture/mag_ellipsoid.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::capture {
namespace {

// Fewest readings a fit is tried on: fit_mag's own minimum.
std::size_t min_points() { return calib::MagCalibrationOptions{}.min_samples; }

}  // namespace

std::vector<Eigen::Vector2d> projected_outline(const Eigen::Vector3d& center,
                                               const Eigen::Matrix3d& shape, int a, int b, int n) {
  // The shadow of {x: xᵀ·S·x <= 1} on axes (a, b) is {p: pᵀ·Σ⁻¹·p <= 1}, Σ the (a, b) block
  // of S⁻¹; with Σ = L·Lᵀ its boundary is L·(cos θ, sin θ).
  const Eigen::Matrix3d inv = shape.inverse();
  Eigen::Matrix2d sigma;
  sigma << inv(a, a), inv(a, b), inv(b, a), inv(b, b);
  const Eigen::Matrix2d L = sigma.llt().matrixL();
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(n));
  const Eigen::Vector2d c(center[a], center[b]);
  for (int i = 0; i < n; ++i) {
    const double th = 2 * kPi * i / n;
    out.push_back(c + L * Eigen::Vector2d(std::cos(th), std::sin(th)));
  }
  return out;
}

MagEllipsoid fit_mag_ellipsoid(const std::vector<Eigen::Vector3d>& points) {
  const calib::MagCalibration fit = calib::fit_mag(points, calib::MagCalibrationOptions{});
  MagEllipsoid e;
  e.center = fit.unaligned.offset;
  e.matrix = fit.unaligned.matrix;
  e.shape = e.matrix.transpose() * e.matrix;
  // A symmetric: its eigenvectors are the semi-axes' directions, 1/eigenvalue their lengths;
  // ascending eigenvalues give the longest semi-axis first.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (e.matrix + e.matrix.transpose()));
  e.radii = eig.eigenvalues().cwiseInverse();
  e.axes = eig.eigenvectors();
  e.center_sigma = fit.offset_sigma;
  e.matrix_sigma = fit.matrix_sigma;
  e.rmse_percent = fit.rmse_after_percent;
  e.points = points.size();
  for (std::size_t k = 0; k < kMagProjections.size(); ++k)
    e.outlines[k] =
        projected_outline(e.center, e.shape, kMagProjections[k][0], kMagProjections[k][1]);
  return e;
}

MagEllipsoidTracker::MagEllipsoidTracker(double growth) : growth_(growth) {
  PLUMB_ENSURE(growth > 1, "MagEllipsoidTracker: the growth must exceed 1");
}

void MagEllipsoidTracker::update(const MagCloud& cloud, bool force) {
  const std::size_t seen = cloud.seen();
  if (cloud.points().size() < min_points() || seen == tried_at_) return;
  if (!force && tried_at_ != 0 &&
      static_cast<double>(seen) < growth_ * static_cast<double>(tried_at_))
    return;
  tried_at_ = seen;
  try {
    ellipsoid_ = fit_mag_ellipsoid(cloud.points());
    message_.clear();
  } catch (const DataError& e) {
    ellipsoid_.reset();
    message_ = e.what();
  }
}

}  // namespace plumb::capture
