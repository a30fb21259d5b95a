#include "plumb/core/geometry.hpp"

#include <gtest/gtest.h>

#include <random>

namespace plumb {
namespace {

TEST(Icosphere, HasTheUsualVertexCounts) {
  EXPECT_EQ(icosphere(0).size(), 12u);
  EXPECT_EQ(icosphere(1).size(), 42u);
  EXPECT_EQ(icosphere(2).size(), 162u);
  for (const auto& v : icosphere(2)) ASSERT_NEAR(v.norm(), 1.0, 1e-15);
}

// Raw counts: a sphere of radius 4096 about an offset many radii away, as a 16-bit
// accelerometer's pose means lie; the normalisation keeps the solve exact.
TEST(FitSphere, RecoversCentreAndRadiusOfOffsetRawCounts) {
  const Eigen::Vector3d centre(30000, -12000, 25000);
  const double radius = 4096;
  std::vector<Eigen::Vector3d> points;
  for (const auto& d : icosphere(1)) points.push_back(centre + radius * d);
  const auto s = fit_sphere(points);
  ASSERT_TRUE(s.has_value());
  EXPECT_LT((s->center - centre).norm(), 1e-6);
  EXPECT_NEAR(1.0 / std::sqrt(s->shape(0, 0)), radius, 1e-6);
  EXPECT_TRUE(s->shape.isApprox(s->shape(0, 0) * Eigen::Matrix3d::Identity()));
}

TEST(FitSphere, NeedsFourPointsThatSpanASphere) {
  EXPECT_FALSE(fit_sphere({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}).has_value());
  const std::vector<Eigen::Vector3d> same(6, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(fit_sphere(same).has_value());
}

}  // namespace
}  // namespace plumb
