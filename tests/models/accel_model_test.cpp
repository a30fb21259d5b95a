#include "plumb/models/accel_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "plumb/formats/equations.hpp"
#include "plumb/sim/random.hpp"
#include "support/test_support.hpp"

namespace plumb::models {
namespace {

AccelModel seed_model() {
  // The seed's published result (DEVELOPERS.md).
  AccelModel m;
  m.nonorthogonality << -0.0156, 0.0531, 0.0034;
  m.scale << 1.0064, 0.9969, 0.9937;
  m.bias << 0.0009, -0.0052, 0.0136;
  return m;
}

TEST(AccelModel, IdentityByDefault) {
  const AccelModel m;
  const Eigen::Vector3d v(0.3, -0.2, 0.9);
  EXPECT_TRUE(test::near_vec(v, m.apply(v, kNoTemperature), 0.0));
}

TEST(AccelModel, InvertUndoesApplyOverSeededTrials) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 500; ++trial) {
    AccelModel m;
    m.bias = sim::draw3(nd, rng) * 100;
    m.scale = Eigen::Vector3d::Constant(1e-3) + 1e-4 * sim::draw3(nd, rng).cwiseAbs();
    m.nonorthogonality = 0.05 * sim::draw3(nd, rng);
    const Eigen::Vector3d raw = sim::draw3(nd, rng) * 1e4;
    ASSERT_TRUE(test::near_vec(raw, m.invert(m.apply(raw, kNoTemperature), kNoTemperature),
                               1e-9 * raw.norm()))
        << "trial " << trial;
    const Eigen::Vector3d cal = sim::draw3(nd, rng);
    ASSERT_TRUE(test::near_vec(cal, m.apply(m.invert(cal, kNoTemperature), kNoTemperature), 1e-12))
        << "trial " << trial;
  }
}

TEST(AccelModel, ParamsRoundTrip) {
  const AccelModel m = seed_model();
  const AccelModel back = AccelModel::from_params(m.params(), m.input_units, m.output_units);
  EXPECT_TRUE(test::near_vec(m.params(), back.params(), 0.0));
}

TEST(AccelModel, TemplatedApplyMatchesMatrixForm) {
  const AccelModel m = seed_model();
  const auto p = m.params();
  const Eigen::Vector3d raw(0.1, -0.7, 0.65);
  Eigen::Vector3d out;
  AccelModel::apply(p.data(), raw.data(), out.data());
  EXPECT_TRUE(test::near_vec(m.apply(raw, kNoTemperature), out, 1e-15));
}

TEST(AccelModel, SeedCompensationCoefficients) {
  // T·S of the seed's T, S, b must give exactly the coefficients the seed prints:
  // 1.0064, -0.0157, 0.9969, 0.0534, 0.0034, 0.9937.
  const auto eq = formats::accel_equations(seed_model());
  ASSERT_EQ(eq.size(), 3u);
  EXPECT_EQ(eq[0], "ACC_fx = 1.0064*acc_nx - 0.0009");
  EXPECT_EQ(eq[1], "ACC_fy = -0.0157*acc_nx + 0.9969*acc_ny + 0.0052");
  EXPECT_EQ(eq[2], "ACC_fz = 0.0534*acc_nx + 0.0034*acc_ny + 0.9937*acc_nz - 0.0135");
}

}  // namespace
}  // namespace plumb::models
