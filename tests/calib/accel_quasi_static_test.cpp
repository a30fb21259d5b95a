// The accelerometer from the quasi-static samples of a slow motion (docs/accel_tumble.md):
// simulated with known truth, every bound from the reported 1-sigma.

#include "plumb/calib/accel_quasi_static.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::calib {
namespace {

using models::AccelModel;

// An MPU-6050-like accelerometer read in m/s^2: a few percent of scale error, 0.1-0.2 m/s^2
// of bias, a few mrad of non-orthogonality.
AccelModel truth_mps2() {
  AccelModel m;
  m.input_units = AccelUnits::kMetersPerSecond2;
  m.output_units = AccelUnits::kMetersPerSecond2;
  m.scale = Eigen::Vector3d(1.012, 0.993, 1.004);
  m.bias << 0.12, -0.08, 0.2;
  m.nonorthogonality << 0.004, -0.006, 0.003;
  return m;
}

// 400 ug/sqrt(Hz) (the MPU-6050's data sheet): 0.039 m/s^2 a sample at 100 Hz; the hand
// adds 0.02 m/s^2 RMS of smooth linear acceleration.
sim::ProtocolOptions slow_tumble(std::uint64_t seed) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.rate_hz = 100;
  o.poses = 0;
  o.tumble_s = 120;
  o.tumble_rate_dps = 25;
  o.hand_accel = 0.02;
  o.gravity = kStandardGravity;
  o.accel = truth_mps2();
  o.gyro.input_units = GyroUnits::kRadPerSecond;
  o.gyro.output_units = GyroUnits::kRadPerSecond;
  o.accel_noise_density = 400e-6 * kStandardGravity;
  o.gyro_noise_density = 1e-4;
  return o;
}

// Error over 1-sigma for each of the nine parameters.
Eigen::Matrix<double, 9, 1> z_scores(const AccelFitSummary& fit, const AccelModel& truth) {
  return (fit.model.params() - truth.params()).cwiseQuotient(fit.sigma);
}

TEST(AccelQuasiStatic, SlowTumbleWithoutPosesRecoversTheModelWithinItsSigma) {
  std::vector<double> z2;
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto rec = sim::simulate_protocol(slow_tumble(seed));
    AccelCalibrationOptions o;
    o.data = AccelData::kAuto;  // the detector's "poses" turn: the tumble
    const auto cal = calibrate_accel(rec.log, o);
    ASSERT_EQ(cal.data, AccelData::kTumble) << describe(cal.data_choice, "g");
    EXPECT_TRUE(cal.poses.empty());
    ASSERT_TRUE(cal.fit.sigma.allFinite() && cal.fit.sigma.minCoeff() > 0);
    const auto z = z_scores(cal.fit, truth_mps2());
    const auto& q = cal.quasi_static_summary;
    std::printf(
        "seed %d: %zu of %zu windows, %zu rejected, scatter %.4f, correlation x%.2f, chi2/dof "
        "%.2f; sigma b (%.4f %.4f %.4f), |z| max %.2f\n",
        static_cast<int>(seed), q.quasi_static, q.windows, q.rejected, q.motion_sigma,
        q.correlation, cal.fit.chi2_per_dof, cal.fit.sigma[0], cal.fit.sigma[1], cal.fit.sigma[2],
        z.cwiseAbs().maxCoeff());
    for (int k = 0; k < 9; ++k) {
      EXPECT_LT(std::abs(z[k]), 4.0) << "seed " << seed << " parameter " << k << ": error "
                                     << z[k] * cal.fit.sigma[k] << ", sigma " << cal.fit.sigma[k];
      z2.push_back(z[k] * z[k]);
    }
    // The noise of a window mean is 0.039/sqrt(20) = 0.009 m/s^2: bias to a few mm/s^2.
    EXPECT_LT(cal.fit.sigma.head<3>().maxCoeff(), 0.01);
    EXPECT_LT(cal.quasi_static_summary.rmse_after, 0.5 * cal.quasi_static_summary.rmse_before);
  }
  // The reported sigma is honest: the RMS z-score over 27 parameters within a factor 2 of 1.
  double m = 0;
  for (double v : z2) m += v;
  const double rms_z = std::sqrt(m / static_cast<double>(z2.size()));
  std::printf("RMS of error / sigma over 3 seeds x 9 parameters: %.2f\n", rms_z);
  EXPECT_GT(rms_z, 0.5);
  EXPECT_LT(rms_z, 2.0);
}

// 60 poses less those with x within 95 deg of up (x never reads above -0.09 g: about 28
// poses remain), then a slow 60 s tumble.
sim::ProtocolOptions poses_missing_x(std::uint64_t seed) {
  sim::ProtocolOptions o = slow_tumble(seed);
  o.poses = 60;
  o.still_start_s = 20;
  o.hold_s = 3;
  o.move_s = 2;
  o.avoid_up = Eigen::Vector3d::UnitX();
  o.avoid_deg = 95;
  o.tumble_s = 60;
  return o;
}

TEST(AccelQuasiStatic, SlowTurnsPinTheBiasThePosesLeaveWeak) {
  const auto rec = sim::simulate_protocol(poses_missing_x(5));
  // The poses alone: the same recording without the turns (the noise draws are the same).
  sim::ProtocolOptions p = poses_missing_x(5);
  p.tumble_s = 0;
  AccelCalibrationOptions o;
  o.data = AccelData::kPoses;
  const auto poses = calibrate_accel(sim::simulate_protocol(p).log, o);
  o.data = AccelData::kBoth;
  const auto both = calibrate_accel(rec.log, o);
  ASSERT_EQ(both.data, AccelData::kBoth);
  EXPECT_GT(both.quasi_static.size(), 100u);
  const auto truth = truth_mps2();
  const double sb_poses = poses.fit.sigma[0], sb_both = both.fit.sigma[0];
  std::printf("b_x 1-sigma: poses %.4f, both %.4f m/s^2 (x%.1f); errors %.4f, %.4f\n", sb_poses,
              sb_both, sb_poses / sb_both, poses.fit.model.bias[0] - truth.bias[0],
              both.fit.model.bias[0] - truth.bias[0]);
  EXPECT_GT(sb_poses / sb_both, 3.0);
  const auto z = z_scores(both.fit, truth);
  for (int k = 0; k < 9; ++k) EXPECT_LT(std::abs(z[k]), 4.0) << "parameter " << k;
  // The motion never outweighs the still poses.
  double w_still = 0, w_motion = 0;
  for (std::size_t i = 0; i < both.fit.pose_sigma.size(); ++i)
    (i < both.poses.size() ? w_still : w_motion) += std::pow(both.fit.pose_sigma[i], -2);
  EXPECT_LE(w_motion, 1.0001 * w_still);
  // auto takes the motion too: it predicts the held-out poses better.
  o.data = AccelData::kAuto;
  const auto chosen = calibrate_accel(rec.log, o);
  EXPECT_EQ(chosen.data, AccelData::kBoth) << describe(chosen.data_choice, "g");
}

TEST(AccelQuasiStatic, AutoKeepsThePosesOfAProtocolRecording) {
  sim::ProtocolOptions p = slow_tumble(3);
  p.poses = 24;
  p.still_start_s = 20;
  p.hold_s = 4;
  p.move_s = 2;
  p.tumble_s = 0;
  const auto rec = sim::simulate_protocol(p);
  AccelCalibrationOptions o;
  o.data = AccelData::kPoses;
  const auto poses = calibrate_accel(rec.log, o);
  o.data = AccelData::kAuto;
  const auto chosen = calibrate_accel(rec.log, o);
  EXPECT_EQ(chosen.data, AccelData::kPoses) << describe(chosen.data_choice, "g");
  EXPECT_EQ(chosen.fit.model.params(), poses.fit.model.params());
  EXPECT_EQ(chosen.fit.sigma, poses.fit.sigma);
}

TEST(AccelQuasiStatic, ViolentMotionIsNotTakenAsQuasiStatic) {
  sim::ProtocolOptions p = slow_tumble(4);
  p.tumble_s = 40;
  p.tumble_rate_dps = 400;
  p.hand_accel = 3.0;
  const auto rec = sim::simulate_protocol(p);
  AccelCalibrationOptions o;
  o.data = AccelData::kTumble;
  try {
    calibrate_accel(rec.log, o);
    FAIL() << "a violent motion was fitted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("quasi-static"), std::string::npos) << e.what();
  }
  o.data = AccelData::kAuto;  // no still start either: both reasons
  EXPECT_THROW(calibrate_accel(rec.log, o), DataError);
}

TEST(AccelQuasiStatic, PipelineSkipsTheGyroscopeAfterATumble) {
  const auto rec = sim::simulate_protocol(slow_tumble(6));
  CalibrationOptions co;
  co.accel.data = AccelData::kAuto;
  const auto r = calibrate(rec.log, co);
  ASSERT_TRUE(r.accel);
  EXPECT_EQ(r.accel->data, AccelData::kTumble);
  EXPECT_FALSE(r.gyro);
  ASSERT_TRUE(r.calibration.accelerometer && r.calibration.accelerometer->fit);
  EXPECT_EQ(r.calibration.accelerometer->fit->data, "tumble");
  // The calibration file says so, and reads back.
  const auto back = io::parse_calibration(io::to_yaml(r.calibration), "round trip");
  ASSERT_TRUE(back.accelerometer && back.accelerometer->fit);
  EXPECT_EQ(back.accelerometer->fit->data, "tumble");
  EXPECT_EQ(back.accelerometer->fit->quasi_static, r.accel->quasi_static.size());
}

TEST(AccelQuasiStatic, DataModeNamesParse) {
  for (auto d : {AccelData::kPoses, AccelData::kTumble, AccelData::kBoth, AccelData::kAuto})
    EXPECT_EQ(parse_accel_data(to_string(d)), d);
  EXPECT_THROW(parse_accel_data("still"), InputError);
}

}  // namespace
}  // namespace plumb::calib
