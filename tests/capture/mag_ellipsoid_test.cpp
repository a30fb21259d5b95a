// The magnetometer's ellipsoid as the live page draws it: a simulated tumble's thinned cloud
// fitted (capture::fit_mag_ellipsoid) against the simulation's hard and soft iron, its
// outlines in the three projections, and the tracker's refits as the cloud grows.

#include "plumb/capture/mag_ellipsoid.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/sim/mag_simulator.hpp"

namespace plumb::capture {
namespace {

sim::MagTumbleRecording tumble(std::uint64_t seed = 11) {
  sim::MagTumbleOptions o;
  o.seed = seed;
  o.noise = 0.005;  // 0.5 % of the field per reading and axis
  return sim::simulate_mag_tumble(o);
}

MagCloud cloud_of(const io::ImuLog& log) {
  MagCloud c;
  for (const auto& m : log.mag_raw) c.add(m);
  return c;
}

// Bound: the fit's Gauss–Newton 1-sigma of each parameter (the residuals scale it, see
// calib/mag_calibrator.hpp), on the 600 readings of the cloud; every error within 5 of
// them, the multiple the magnetometer fit's own tests take.
TEST(MagEllipsoid, CloudsEllipsoidIsTheSimulatedIronWithinItsSigma) {
  const auto rec = tumble();
  const MagCloud cloud = cloud_of(rec.log);
  ASSERT_GT(cloud.points().size(), 300u);  // 6000 readings at stride 16
  const MagEllipsoid e = fit_mag_ellipsoid(cloud.points());
  EXPECT_EQ(e.points, cloud.points().size());
  const Eigen::Matrix3d& At = rec.truth_mag.matrix;
  for (int k = 0; k < 3; ++k) {
    ASSERT_GT(e.center_sigma[k], 0.0);
    EXPECT_LE(std::abs(e.center[k] - rec.truth_mag.offset[k]), 5 * e.center_sigma[k]) << k;
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_LE(std::abs(e.matrix(r, c) - At(r, c)), 5 * e.matrix_sigma(r, c)) << r << "," << c;
  // The shape and the semi-axes are A's: radii 1600, 1100, 700 raw, longest first.
  EXPECT_TRUE(e.shape.isApprox(e.matrix.transpose() * e.matrix, 1e-12));
  EXPECT_GT(e.radii[0], e.radii[1]);
  EXPECT_GT(e.radii[1], e.radii[2]);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR((e.matrix * e.axes.col(k)).norm() * e.radii[k], 1.0, 1e-9) << k;
  // The RMS off it is the noise (0.5 %): an RMS of N ≈ 375 residuals has a relative 1-sigma
  // of 1/√(2N) ≈ 3.7 %, so within 4 of them (15 %).
  EXPECT_NEAR(e.rmse_percent, 0.5, 0.15 * 0.5);
  // The same call as the calibration's fit of those points.
  const auto fit = calib::fit_mag(cloud.points(), {});
  EXPECT_EQ(e.center, fit.unaligned.offset);
  EXPECT_EQ(e.matrix, fit.unaligned.matrix);
}

// Each outline point is on the boundary of the shadow: p·Σ⁻¹·p = 1, Σ the projection's block
// of shape⁻¹; and the shadow's half-width along each axis is √Σ_aa.
TEST(MagEllipsoid, OutlinesBoundTheShadowInEachProjection) {
  const auto rec = tumble(12);
  const MagEllipsoid e = fit_mag_ellipsoid(cloud_of(rec.log).points());
  const Eigen::Matrix3d inv = e.shape.inverse();
  for (std::size_t k = 0; k < kMagProjections.size(); ++k) {
    const int a = kMagProjections[k][0], b = kMagProjections[k][1];
    Eigen::Matrix2d sigma;
    sigma << inv(a, a), inv(a, b), inv(b, a), inv(b, b);
    const Eigen::Matrix2d si = sigma.inverse();
    ASSERT_EQ(e.outlines[k].size(), static_cast<std::size_t>(kMagOutlinePoints));
    double lo = 1e300, hi = -1e300;
    for (const Eigen::Vector2d& p : e.outlines[k]) {
      const Eigen::Vector2d d = p - Eigen::Vector2d(e.center[a], e.center[b]);
      EXPECT_NEAR(d.dot(si * d), 1.0, 1e-9);
      lo = std::min(lo, p[0]);
      hi = std::max(hi, p[0]);
    }
    // 72 points: the widest sampled is within 1 − cos(2.5°) of the true half-width.
    EXPECT_NEAR((hi - lo) / 2, std::sqrt(sigma(0, 0)), 1e-3 * std::sqrt(sigma(0, 0))) << k;
  }
}

TEST(MagEllipsoid, TrackerRefitsWhenTheReadingsGrowByItsRatio) {
  const auto rec = tumble(13);
  MagCloud cloud;
  MagEllipsoidTracker t(1.25);
  std::vector<std::size_t> fitted_at;
  for (const auto& m : rec.log.mag_raw) {
    cloud.add(m);
    t.update(cloud);
    if (t.tried_at() != 0 && (fitted_at.empty() || t.tried_at() != fitted_at.back()))
      fitted_at.push_back(t.tried_at());
  }
  EXPECT_EQ(fitted_at.front(), 50u);
  // Tried from fit_mag's 50 readings on; each refit at least 1.25 × the readings of the one
  // before: far fewer fits than readings.
  ASSERT_GE(fitted_at.size(), 2u);
  for (std::size_t i = 1; i < fitted_at.size(); ++i)
    EXPECT_GE(static_cast<double>(fitted_at[i]), 1.25 * static_cast<double>(fitted_at[i - 1]));
  EXPECT_LT(fitted_at.size(), 30u);
  // Forced at the end: the whole cloud.
  t.update(cloud, true);
  ASSERT_TRUE(t.ellipsoid());
  EXPECT_EQ(t.ellipsoid()->points, cloud.points().size());
  EXPECT_TRUE(t.message().empty());
  // Readings in a plane do not pin an ellipsoid: none, and why.
  MagCloud flat;
  for (int i = 0; i < 200; ++i)
    flat.add(Eigen::Vector3d(std::cos(i * 0.1) * 500, std::sin(i * 0.1) * 300, 40));
  MagEllipsoidTracker f;
  f.update(flat, true);
  EXPECT_FALSE(f.ellipsoid());
  EXPECT_FALSE(f.message().empty());
}

}  // namespace
}  // namespace plumb::capture
