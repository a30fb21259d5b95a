// plan_accel against the fitter it predicts: seeded simulations of the planned protocol, fitted
// by calibrate_accel, must scatter as the plan says; and the plan's scaling and refusals.

#include "plumb/calib/plan.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "support/protocol_options.hpp"

namespace plumb::calib {
namespace {

AccelPlanOptions plan_for(const sim::ProtocolOptions& p) {
  AccelPlanOptions o;
  o.poses = p.poses;
  o.hold_s = p.hold_s;
  o.still_start_s = p.still_start_s;
  o.rate_hz = p.rate_hz;
  o.accel_noise_density = p.accel_noise_density;
  o.gravity = p.gravity;
  o.directions = sim::spread_directions(p.poses, p.seed);  // the simulator's poses
  return o;
}

// 40 seeded recordings: the RMS of each parameter's error (the truth is known, so the RMS is
// the standard deviation about zero) against the RMS of the planned sigma over the same
// seeds (each seed spins the pose set). The RMS of 40 normal draws has a relative error of
// about 1/sqrt(80) = 11 %, so 35 % is a 3-sigma bound.
TEST(PlanAccel, PredictedSigmaMatchesTheScatterOfSimulatedFits) {
  constexpr int kRuns = 40;
  const double density = 150e-6;  // g/sqrt(Hz)
  Eigen::Matrix<double, 9, 1> err2 = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 1> pred2 = Eigen::Matrix<double, 9, 1>::Zero();
  for (int run = 0; run < kRuns; ++run) {
    auto p = test::physical_protocol(100, 24, 1000 + static_cast<std::uint64_t>(run));
    p.accel_noise_density = density;
    p.with_gyro = true;
    const AccelPlan plan = plan_accel(plan_for(p));
    const auto rec = sim::simulate_protocol(p);
    AccelCalibrationOptions co;
    co.input_units = AccelUnits::kG;
    co.output_units = AccelUnits::kG;
    const auto cal = calibrate_accel(rec.log, co);
    ASSERT_EQ(cal.poses.size(), 24u) << "run " << run;
    const auto err = (cal.fit.model.params() - p.accel.params()).eval();
    err2 += err.cwiseAbs2();
    pred2 += plan.sigma.cwiseAbs2();
  }
  const auto& names = accel_param_names();
  for (int k = 0; k < 9; ++k) {
    const double empirical = std::sqrt(err2[k] / kRuns), predicted = std::sqrt(pred2[k] / kRuns);
    std::printf("%-5s predicted %.3e  empirical %.3e  ratio %.3f\n", names[k].c_str(), predicted,
                empirical, empirical / predicted);
    EXPECT_NEAR(empirical / predicted, 1.0, 0.35) << names[k];
  }
}

TEST(PlanAccel, SigmaScalesAsOneOverRootHoldAndWithTheNoiseDensity) {
  AccelPlanOptions o;
  o.poses = 24;
  o.hold_s = 3;  // the detector keeps 1.8 s (1 s window, 0.1 s trims)
  o.rate_hz = 200;
  o.accel_noise_density = 100e-6;
  const AccelPlan base = plan_accel(o);
  ASSERT_GT(base.sigma.minCoeff(), 0);
  o.hold_s = 1.2 + 4 * 1.8;
  const AccelPlan longer = plan_accel(o);
  EXPECT_LT((longer.sigma - base.sigma / 2).cwiseAbs().maxCoeff(), 1e-12 * base.sigma.maxCoeff());
  o.hold_s = 3;
  o.accel_noise_density = 300e-6;
  const AccelPlan noisier = plan_accel(o);
  EXPECT_LT((noisier.sigma - base.sigma * 3).cwiseAbs().maxCoeff(), 1e-12 * base.sigma.maxCoeff());
  // The rate at a fixed hold and density does not matter: more samples, each noisier.
  o.accel_noise_density = 100e-6;
  o.rate_hz = 50;
  EXPECT_LT((plan_accel(o).sigma - base.sigma).cwiseAbs().maxCoeff(),
            1e-12 * base.sigma.maxCoeff());
}

TEST(PlanAccel, DefaultCubeSetIsWellConditionedAndPoseNoiseIsDensityOverRootHold) {
  AccelPlanOptions o;
  o.poses = 26;
  o.hold_s = 5.2;  // 4 s kept
  o.accel_noise_density = 150e-6;
  const AccelPlan plan = plan_accel(o);
  EXPECT_DOUBLE_EQ(plan.kept_s, 4.0);
  EXPECT_EQ(plan.distinct_orientations, 26u);
  EXPECT_TRUE(plan.weak_parameters.empty());
  EXPECT_TRUE(plan.missing_orientations.empty());
  EXPECT_LT(plan.condition_number, 20);
  EXPECT_NEAR(plan.sigma_pose, 150e-6 / 2, 1e-15);
  // A bias is seen by the poses along its axis: sigma between sigma_pose/sqrt(N) and sigma_pose.
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(plan.sigma[k], plan.sigma_pose / std::sqrt(26.0));
    EXPECT_LT(plan.sigma[k], plan.sigma_pose);
  }
}

TEST(PlanAccel, AHoldTheDetectorWouldDropIsRefused) {
  AccelPlanOptions o;
  o.hold_s = 2;  // 0.8 s kept, below the detector's 1 s
  o.accel_noise_density = 150e-6;
  try {
    (void)plan_accel(o);
    FAIL() << "a 2 s hold accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("hold each pose 2.2 s or longer"), std::string::npos)
        << e.what();
  }
}

TEST(PlanAccel, FewerThanNinePosesAreNotDeterminable) {
  AccelPlanOptions o;
  o.poses = 8;
  o.accel_noise_density = 150e-6;
  try {
    (void)plan_accel(o);
    FAIL() << "8 poses accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("plan 9 or more"), std::string::npos) << e.what();
  }
}

TEST(PlanAccel, PosesInOnePlaneNameTheMissingOrientations) {
  AccelPlanOptions o;
  o.poses = 24;
  o.accel_noise_density = 150e-6;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * 3.14159265358979 * i / 12;
    o.directions.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  try {
    (void)plan_accel(o);
    FAIL() << "a planar pose set accepted";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("z near +g"), std::string::npos) << what;
    EXPECT_NE(what.find("z near -g"), std::string::npos) << what;
    EXPECT_NE(what.find("b_z"), std::string::npos) << what;
  }
}

TEST(PlanAccel, RepeatedOrientationsAreNotDistinct) {
  AccelPlanOptions o;
  o.poses = 24;
  o.accel_noise_density = 150e-6;
  o.directions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  try {
    (void)plan_accel(o);
    FAIL() << "6 orientations repeated 4 times accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("only 6 distinct orientations"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace plumb::calib
