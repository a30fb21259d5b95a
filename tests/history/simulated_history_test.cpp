// The history of a simulated device: 8 sessions calibrated from recordings of the same true
// parameters (different seeds) are consistent within the sigmas the calibrations report; a
// 9th whose accelerometer bias moved by 5 of its sigma is flagged naming b_x; the same 8
// with their sigmas understated twice are flagged as inconsistent. Through the store, so
// what is stored is what is judged.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "plumb/calib/pipeline.hpp"
#include "plumb/history/repeatability.hpp"
#include "plumb/history/store.hpp"
#include "support/protocol_options.hpp"
#include "support/test_support.hpp"

namespace plumb::history {
namespace {

// A short protocol (16 poses, 100 s at 100 Hz): a calibration takes a fraction of a second.
sim::ProtocolOptions protocol(std::uint64_t seed) {
  auto o = test::physical_protocol(100, 16, seed);
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 2e-4;
  return o;
}

Recording day(int k) {
  Recording r;
  r.device = "imu-sim";
  r.log_name = "simulated seed " + std::to_string(k);
  r.recorded_unix_s = 1.7e9 + 86400.0 * k;
  return r;
}

class SimulatedHistory : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
      results_->push_back(calib::calibrate(sim::simulate_protocol(protocol(seed)).log));
  }
  static inline auto* results_ = new std::vector<calib::CalibrationResult>;
  test::TempDir dir_;
};

TEST_F(SimulatedHistory, EightSessionsOfOneTruthAreConsistent) {
  Store store(dir_.path("cal.db"), Store::Access::kReadWrite);
  for (int k = 0; k < 8; ++k) store.add((*results_)[k], day(k));
  const DeviceHistory h = device_history(store, "imu-sim");
  ASSERT_EQ(h.sessions.size(), 8u);
  // accel.bias/scale/T, gyro.bias/matrix: each at alpha = 0.01 (the default).
  ASSERT_EQ(h.repeatability.size(), 5u);
  for (const auto& g : h.repeatability) {
    EXPECT_TRUE(g.consistent) << g.group << ": chi2 " << g.chi2 << " on " << g.dof
                              << " dof, p = " << g.p_value;
    EXPECT_EQ(g.sessions, 8u);
  }
}

TEST_F(SimulatedHistory, ABiasMovedByFiveSigmaIsFlaggedAndNamed) {
  double sigma_bx = 0;
  for (int k = 0; k < 8; ++k) sigma_bx += (*(*results_)[k].calibration.accelerometer->sigma)[0] / 8;
  // A 9th session whose true x bias moved by 5 of its sigma, recorded 5 times (seeds 9-13),
  // each against the same 8. Its z is about N(4.7, 1) (5 sigma against sqrt(1 + 1/8) of the
  // combined sigma): past drift_z = 3 with probability 0.96, so at least 3 of the 5 are
  // flagged (fewer has odds below 1e-3), each naming b_x first with z > 3.
  int flagged = 0;
  for (std::uint64_t seed = 9; seed <= 13; ++seed) {
    Store store(dir_.path(fmt::format("cal{}.db", seed)), Store::Access::kReadWrite);
    for (int k = 0; k < 8; ++k) store.add((*results_)[k], day(k));
    auto moved = protocol(seed);
    moved.accel.bias[0] += 5 * sigma_bx;
    const auto id = store.add(calib::calibrate(sim::simulate_protocol(moved).log), day(8));
    const DeviceHistory h = device_history(store, "imu-sim");
    const SessionDrift& last = h.drift.back();
    ASSERT_EQ(last.session_id, id);
    ASSERT_EQ(last.earlier, 8u);
    const GroupDrift* bias = nullptr;
    for (const auto& g : last.groups)
      if (g.group == "accel.bias") bias = &g;
    ASSERT_TRUE(bias);
    if (!bias->drifted) continue;
    ++flagged;
    ASSERT_FALSE(bias->moved.empty());
    EXPECT_EQ(bias->moved[0].name, "b_x") << "seed " << seed;
    EXPECT_GT(bias->moved[0].z, 3.0) << "seed " << seed;
  }
  EXPECT_GE(flagged, 3);
}

TEST_F(SimulatedHistory, SigmasUnderstatedTwiceAreFlagged) {
  Store store(dir_.path("cal.db"), Store::Access::kReadWrite);
  for (int k = 0; k < 8; ++k) {
    auto groups = parameter_groups((*results_)[k]);
    for (auto& g : groups) g.covariance /= 4;
    store.add((*results_)[k].calibration, groups, day(k));
  }
  // chi-square about 4 times its dof (21 or 63): missed at alpha = 0.01 with probability
  // 1.2 % (21 dof) or below 1e-9 (63).
  for (const auto& g : device_history(store, "imu-sim").repeatability)
    EXPECT_FALSE(g.consistent) << g.group << ": chi2 " << g.chi2 << " on " << g.dof << " dof";
}

}  // namespace
}  // namespace plumb::history
