#include "plumb/models/mag_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "plumb/sim/random.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

TEST(MagModel, DefaultIsIdentity) {
  const models::MagModel m;
  const Eigen::Vector3d x(0.3, -0.2, 0.5);
  EXPECT_TRUE(test::near_vec(x, m.apply(x), 0.0));
  EXPECT_FALSE(m.aligned_to_accelerometer);
}

TEST(MagModel, ApplyIsMatrixTimesRawMinusOffset) {
  models::MagModel m;
  m.offset = Eigen::Vector3d(6000, 250, 3450);
  m.matrix << 1.0 / 740, 1e-5, 0, 1e-5, 1.0 / 1084, 2e-5, 0, 2e-5, 1.0 / 1606;
  const Eigen::Vector3d raw(6500, -300, 4000);
  EXPECT_TRUE(test::near_vec(m.matrix * (raw - m.offset), m.apply(raw), 1e-15));
}

TEST(MagModel, InvertUndoesApplyOverManySeededModels) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 200; ++trial) {
    models::MagModel m;
    m.offset = 1000 * sim::draw3(nd, rng);
    Eigen::Matrix3d B = Eigen::Matrix3d::Identity() * 2;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) B(r, c) += 0.3 * nd(rng);
    const Eigen::Quaterniond q(sim::draw4(nd, rng));
    m.matrix = q.normalized().toRotationMatrix() * (B.transpose() * B) * 1e-3;
    m.aligned_to_accelerometer = true;
    const Eigen::Vector3d x = 1000 * sim::draw3(nd, rng);
    const Eigen::Vector3d back = m.invert(m.apply(x));
    ASSERT_TRUE(test::near_vec(x, back, 1e-9 * (1 + x.norm()))) << "trial " << trial;
    const Eigen::Vector3d f = sim::draw3(nd, rng);
    ASSERT_TRUE(test::near_vec(f, m.apply(m.invert(f)), 1e-9)) << "trial " << trial;
  }
}

}  // namespace
}  // namespace plumb
