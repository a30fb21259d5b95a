// Sessions recorded the way people record, against their truth: holds of 1-3 s whose last
// three (the only ones with z down) are joined by slow turns, and holds that never put +x up
// with slow turns between them that do (docs/still_detection.md "Cutting at turns",
// docs/accel_tumble.md "Which data").

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::calib {
namespace {

// The CLI's simulated MEMS part (plumb simulate): raw counts, 150 µg/√Hz, 100 Hz, shuffled
// holds of 2 ± 1 s.
sim::ProtocolOptions people_record(std::uint64_t seed) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.rate_hz = 100;
  o.hold_s = 2;
  o.hold_spread_s = 1;
  o.move_s = 1.5;
  o.shuffle_poses = true;
  o.quantize = true;
  o.accel.input_units = AccelUnits::kCounts;
  o.accel.output_units = AccelUnits::kG;
  o.accel.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) / 16384.0;
  o.accel.bias << 15, -85, 223;
  o.accel.nonorthogonality << -0.0156, 0.0531, 0.0034;
  o.gyro.input_units = GyroUnits::kCounts;
  o.gyro.output_units = GyroUnits::kDegPerSecond;
  o.gyro.matrix = Eigen::Matrix3d::Identity() / 131.0;
  o.gyro.bias << -427.5, 147.9, -80.7;
  o.accel_noise_density = 150e-6;
  o.accel_bias_walk = 1e-5;
  o.gyro_noise_density = 0.005;
  o.gyro_bias_walk = 1e-4;
  o.record_truth = true;
  return o;
}

bool weak_pose_set(const AccelFitSummary& f) {
  return !f.weak_parameters.empty() || !f.missing_orientations.empty();
}

// The truth a session's calibration estimates: the model with the bias the sensor had over
// the session, its bias plus the mean of its random walk (in raw units). At 1e-5 g/s/sqrt(Hz)
// the walk moves the bias by about 1e-5 * sqrt(700/3) = 1.5e-4 g (2.5 counts) from its start in a
// 700 s session, several times the sigma of a bias that the turns determine.
models::AccelModel session_truth(const sim::ProtocolOptions& o, const sim::ProtocolRecording& rec) {
  Eigen::Vector3d walk = Eigen::Vector3d::Zero();
  for (const auto& w : rec.truth_accel_walk) walk += w;
  walk /= static_cast<double>(rec.truth_accel_walk.size());
  models::AccelModel truth = o.accel;
  truth.bias += o.accel.matrix().inverse() * walk;
  return truth;
}

// The largest |error| / sigma over `which` (AccelModel::Params indices).
double worst_z(const AccelCalibration& c, const models::AccelModel& truth,
               std::initializer_list<int> which) {
  const models::AccelModel::Params e = c.fit.model.params() - truth.params();
  double z = 0;
  for (int k : which) z = std::max(z, std::abs(e[k]) / c.fit.sigma[k]);
  return z;
}

const std::initializer_list<int> kAll = {0, 1, 2, 3, 4, 5, 6, 7, 8};

// 24 holds after a 2 s first hold; the three nearest z down come last, each reached by a turn
// peaking at 10 deg/s. Before the cut at turns those three and their turns passed for a 5 s
// still start, whose 1 s window then lost most of the short holds (9 to 16 poses found).
TEST(HardSessions, HoldsJoinedBySlowTurnsAreEachAPose) {
  for (std::uint64_t seed : {1, 2, 3}) {
    sim::ProtocolOptions o = people_record(seed);
    o.poses = 25;
    o.still_start_s = 2;
    o.slow_turn_poses = 3;
    o.slow_turn_up = -Eigen::Vector3d::UnitZ();
    o.slow_turn_dps = 10;
    const auto rec = sim::simulate_protocol(o);
    const AccelCalibration c = calibrate_accel(rec.log, {});
    std::printf(
        "[ slow turns ] seed %d: %zu poses, data %s, worst |error|/sigma %.2f, "
        "amplification %.3g\n",
        static_cast<int>(seed), c.poses.size(), std::string(to_string(c.data)).c_str(),
        worst_z(c, session_truth(o, rec), kAll), c.fit.worst_amplification);
    EXPECT_GE(c.poses.size(), 24u) << seed;
    EXPECT_FALSE(weak_pose_set(c.fit)) << seed;
    // 27 parameters over the three seeds at 3 sigma: a normal error's odds 7 % in all.
    EXPECT_LT(worst_z(c, session_truth(o, rec), kAll), 3.0) << seed;
  }
}

// 40 directions less those within 85 deg of +x up: no hold has +x up. With `via`, every move
// turns (peaking at 15 deg/s) through +x up.
sim::ProtocolOptions never_x_up(std::uint64_t seed, bool via) {
  sim::ProtocolOptions o = people_record(seed);
  o.poses = 40;
  o.still_start_s = 10;
  o.avoid_up = Eigen::Vector3d::UnitX();
  o.avoid_deg = 85;
  if (via) o.turn_via_up = Eigen::Vector3d::UnitX();
  o.slow_turn_dps = 15;
  return o;
}

TEST(HardSessions, TurnsThroughADirectionNoHoldCoversDetermineItsParameters) {
  const std::initializer_list<int> kWeak = {0, 3, 6, 7};  // b_x, s_x, t_yx, t_zx
  for (std::uint64_t seed : {1, 2, 3}) {
    const sim::ProtocolOptions o = never_x_up(seed, true);
    const auto rec = sim::simulate_protocol(o);
    const AccelCalibration c = calibrate_accel(rec.log, {});
    AccelCalibrationOptions poses_only;
    poses_only.data = AccelData::kPoses;
    const AccelCalibration p = calibrate_accel(rec.log, poses_only);
    const models::AccelModel truth = session_truth(o, rec);
    std::printf(
        "[ turns via +x ] seed %d: data %s (%s), worst |error|/sigma %.2f (all nine %.2f), "
        "amplification %.3g -> %.3g; sigma of b_x, s_x, t_yx, t_zx %.1fx, %.1fx, %.1fx, %.1fx "
        "smaller than the poses'\n",
        static_cast<int>(seed), std::string(to_string(c.data)).c_str(),
        describe(c.data_choice, "g").substr(0, 40).c_str(), worst_z(c, truth, kWeak),
        worst_z(c, truth, kAll), p.fit.worst_amplification, c.fit.worst_amplification,
        p.fit.sigma[0] / c.fit.sigma[0], p.fit.sigma[3] / c.fit.sigma[3],
        p.fit.sigma[6] / c.fit.sigma[6], p.fit.sigma[7] / c.fit.sigma[7]);
    EXPECT_TRUE(weak_pose_set(p.fit)) << seed;  // the poses alone are weak
    EXPECT_EQ(c.data, AccelData::kBoth) << seed;
    EXPECT_FALSE(weak_pose_set(c.fit)) << seed;
    // The direction no hold covers is determined by the turns: the sigmas of the four
    // parameters the poses leave weak fall 3x or more. Every parameter stays within 3 of its
    // sigma of the session's truth (27 at 3 sigma over the seeds: 7 % odds in all).
    for (int k : kWeak) EXPECT_GE(p.fit.sigma[k] / c.fit.sigma[k], 3.0) << seed << " " << k;
    EXPECT_LT(worst_z(c, truth, kAll), 3.0) << seed;
  }
}

// The same holds with quick straight moves: the motion covers little of +x, and the poses and
// their warning are kept (or the tumble stands in when too few holds are found).
TEST(HardSessions, WithoutTheTurnsThePosesKeepTheirWarning) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto rec = sim::simulate_protocol(never_x_up(seed, false));
    const AccelCalibration c = calibrate_accel(rec.log, {});
    std::printf("[ no turns ] seed %d: data %s, %zu poses\n", static_cast<int>(seed),
                std::string(to_string(c.data)).c_str(), c.poses.size());
    EXPECT_NE(c.data_choice.reason, AccelDataReason::kMotionDeterminesWeak) << seed;
    if (c.data == AccelData::kPoses) EXPECT_TRUE(weak_pose_set(c.fit)) << seed;
  }
}

}  // namespace
}  // namespace plumb::calib
