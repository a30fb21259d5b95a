// The live session against simulated recordings: the still start, poses, coverage, the
// running fit and completion, sample by sample as plumb record sees them.

#include "plumb/capture/live_session.hpp"

#include <gtest/gtest.h>

#include <set>

#include "plumb/sim/protocol_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb::capture {
namespace {

// The MPU-6050-like part `plumb simulate` makes: raw counts, typical noise.
sim::ProtocolOptions protocol(int poses, std::uint64_t seed = 5) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.poses = poses;
  o.rate_hz = 100;
  o.still_start_s = 15;
  o.hold_s = 3;
  o.move_s = 2;
  o.accel.input_units = AccelUnits::kCounts;
  o.accel.output_units = AccelUnits::kG;
  o.accel.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) / 16384.0;
  o.accel.bias << 15, -85, 223;
  o.accel.nonorthogonality << -0.0156, 0.0531, 0.0034;
  o.gyro.input_units = GyroUnits::kCounts;
  o.gyro.output_units = GyroUnits::kDegPerSecond;
  o.gyro.matrix = Eigen::Matrix3d::Identity() / 131.0;
  o.gyro.bias << -427.5, 147.9, -80.7;
  o.quantize = true;
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 0.005;
  return o;
}

void feed(LiveSession& s, const io::ImuLog& log, double until_s = 1e300) {
  for (std::size_t i = 0; i < log.size() && log.t_s[i] < until_s; ++i)
    s.add(log.t_s[i], log.accel_raw[i], log.has_gyro() ? &log.gyro_raw[i] : nullptr);
}

TEST(LiveSession, CoverageCellsAreTheirOwnNearestAndNamed) {
  const auto& d = coverage_directions();
  std::set<std::string> names;
  for (int i = 0; i < kCoverageCells; ++i) {
    ASSERT_EQ(coverage_cell_of(d[static_cast<std::size_t>(i)]), i);
    ASSERT_NEAR(d[static_cast<std::size_t>(i)].norm(), 1.0, 1e-12);
    names.insert(coverage_cell_name(i));
  }
  EXPECT_EQ(names.size(), 26u);
  EXPECT_EQ(coverage_cell_name(0), "+Z");
  EXPECT_EQ(coverage_cell_name(kCoverageCells - 1), "-Z");
  EXPECT_EQ(coverage_cell_name(10), "+X+Y");
}

TEST(LiveSession, FollowsAProtocolToCompletion) {
  const auto rec = sim::simulate_protocol(protocol(24));
  LiveSession s;
  EXPECT_EQ(s.state(), LiveState::kWaiting);
  feed(s, rec.log, 5.0);
  EXPECT_EQ(s.state(), LiveState::kStillStart);
  EXPECT_NEAR(s.still_start_remaining_s(), 5.0, 0.05);
  EXPECT_FALSE(s.complete());
  feed(s, rec.log, 1e300);
  EXPECT_TRUE(s.still_start_done());
  EXPECT_EQ(s.still_start_restarts(), 0);
  // Every simulated pose is found, none twice.
  EXPECT_EQ(s.poses().size(), 24u);
  ASSERT_TRUE(s.fit_ok()) << s.fit_message();
  EXPECT_LT(s.fit()->rmse_after, 1e-3);  // g
  EXPECT_GE(s.cells_covered(), 13);
  for (int k = 0; k < 3; ++k) EXPECT_GT(s.rotation_deg()[k], 180.0) << k;
  const auto c = s.completion();
  EXPECT_TRUE(c.complete) << ::testing::PrintToString(c.missing);
  // The pose directions under the fitted model are the simulator's, to a fraction of a degree.
  for (std::size_t i = 0; i < s.poses().size(); ++i) {
    const Eigen::Vector3d truth = rec.orientations[i].conjugate() * Eigen::Vector3d::UnitZ();
    ASSERT_LT(std::acos(std::min(1.0, truth.dot(s.pose_directions()[i]))) * kDegPerRad, 0.5) << i;
  }
}

TEST(LiveSession, CompletesAtTheTwentiethPoseAndSaysWhatIsMissingBefore) {
  const auto rec = sim::simulate_protocol(protocol(24));
  LiveSession s;
  std::size_t complete_at = 0;
  for (std::size_t i = 0; i < rec.log.size(); ++i) {
    s.add(rec.log.t_s[i], rec.log.accel_raw[i], &rec.log.gyro_raw[i]);
    if (s.complete()) {
      complete_at = i;
      break;
    }
  }
  ASSERT_GT(complete_at, 0u);
  EXPECT_EQ(s.poses().size(), 20u);
  // Pose 20 (index 19) is held from 15 + 19 * 5 - 3 s; complete 2 s into the hold.
  EXPECT_NEAR(rec.log.t_s[complete_at], 15.0 + 19 * 5.0 - 3.0 + 2.0, 0.6);

  LiveSession few;
  feed(few, rec.log, 15.0 + 5 * 5.0);
  const auto c = few.completion();
  EXPECT_FALSE(c.complete);
  ASSERT_FALSE(c.missing.empty());
  EXPECT_EQ(c.missing[0], "14 more poses (6 of 20)");
  EXPECT_GE(few.suggested_cell(), 0);
}

TEST(LiveSession, AMovementRestartsTheStillStart) {
  auto o = protocol(3);
  const auto rec = sim::simulate_protocol(o);
  LiveSession s;
  // 3 s still, then a jolt, then still again: the countdown starts over after the jolt.
  Eigen::Vector3d jolt(3000, -2000, 1000);
  for (std::size_t i = 0; i < rec.log.size(); ++i) {
    const double t = rec.log.t_s[i];
    if (t > 12.0) break;
    Eigen::Vector3d a = rec.log.accel_raw[i];
    if (t > 3.0 && t < 3.3) a += jolt * std::sin((t - 3.0) / 0.3 * kPi);
    s.add(t, a, &rec.log.gyro_raw[i]);
  }
  EXPECT_GE(s.still_start_restarts(), 1);
  EXPECT_FALSE(s.still_start_done());
  EXPECT_EQ(s.state(), LiveState::kStillStart);
  EXPECT_GT(s.still_start_remaining_s(), 0.5);
}

TEST(LiveSession, IgnoresSamplesOutOfOrderAndWorksWithoutAGyro) {
  auto o = protocol(12);
  o.with_gyro = false;
  const auto rec = sim::simulate_protocol(o);
  LiveSession s;
  for (std::size_t i = 0; i < rec.log.size(); ++i) {
    s.add(rec.log.t_s[i], rec.log.accel_raw[i], nullptr);
    s.add(rec.log.t_s[i] - 0.5, Eigen::Vector3d::Zero(), nullptr);  // ignored
  }
  EXPECT_FALSE(s.has_gyro());
  EXPECT_EQ(s.poses().size(), 12u);
  EXPECT_EQ(s.samples(), rec.log.size());
  const auto c = s.completion();
  for (const auto& m : c.missing) EXPECT_EQ(m.find("rotation"), std::string::npos) << m;
}

}  // namespace
}  // namespace plumb::capture
