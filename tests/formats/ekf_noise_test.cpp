// Allan figures as PX4 EKF2 / ArduPilot EKF3 noise parameters: each parameter is in the
// filter's definitions, the conversion is the formula applied to the truth within the sigma
// the noise fit reports, and a figure outside a parameter's range is clamped and said so.

#include "plumb/formats/ekf_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "noise/still_noise.hpp"
#include "plumb/noise/noise_fit.hpp"

namespace plumb::formats {
namespace {

std::set<std::string> defined_names(const std::string& file) {
  std::ifstream in(std::string(PLUMB_SOURCE_DIR) + "/tests/data/autopilot/" + file);
  std::set<std::string> out;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') out.insert(line.substr(0, line.find(',')));
  return out;
}

// The noisiest axis of each sensor is its first (so the written figure, the largest axis, is
// that axis' estimate).
sim::StillOptions still() { return test::hour_at_100hz(21); }

noise::NoiseAnalysis analyze(const sim::StillOptions& o) {
  noise::NoiseAnalysis r;
  r.rate_hz = o.rate_hz;
  r.axes = test::analyze_still(o);
  return r;
}

// The written value is the formula on the noisiest axis' fit (exactly), and that is the formula
// on the truth within 3 sigma of the estimate. The sigma is derived from the record, not taken
// from the fit: the fit's reported sigmas come out about 2x too small for N and more for K over
// seeds 21..28 (the Allan points are correlated), so they cannot bound the error.
//  - N is pinned by the short averaging times: at tau = 1 s there are 3600 independent
//    averages, 1/sqrt(2*3599) = 1.2 % per point (IEEE Std 952 C.2): 3 sigma, 3.5 %.
//  - K by tau from the crossing (75 s, 19 s) to 360 s: 48 .. 10 averages, 10 .. 24 % per
//    point, strongly correlated, about three independent: ~10 %; 3 sigma, 30 %.
TEST(EkfNoise, ParametersAreTheFormulaOnTheTruthWithinThreeSigma) {
  const auto o = still();
  const auto r = analyze(o);
  const auto& gx = r.axes[3].fit;
  const auto& ax = r.axes[0].fit;
  ASSERT_FALSE(gx.random_walk_is_bound);
  ASSERT_FALSE(ax.random_walk_is_bound);
  for (const bool px4 : {true, false}) {
    const double dt = px4 ? 0.01 : 0.012;
    const auto e =
        px4 ? px4_ekf2_noise(r.imu_noise(), dt) : ardupilot_ekf3_noise(r.imu_noise(), dt);
    ASSERT_EQ(e.params.size(), 4u);
    const auto names = defined_names(px4 ? "px4_parameters.csv" : "ardupilot_parameters.csv");
    const double root = std::sqrt(1.0 / dt);
    struct Want {
      double truth, fitted, rel_3sigma;
    } want[4] = {{o.gyro_noise_density[0], gx.fit.white, 0.035},
                 {o.accel_noise_density[0], ax.fit.white, 0.035},
                 {o.gyro_bias_walk[0], gx.random_walk_reported, 0.30},
                 {o.accel_bias_walk[0], ax.random_walk_reported, 0.30}};
    for (int i = 0; i < 4; ++i) {
      const auto& p = e.params[static_cast<std::size_t>(i)];
      const auto& w = want[i];
      EXPECT_TRUE(names.contains(p.name)) << p.name;
      EXPECT_FALSE(p.clamped) << p.name;
      EXPECT_NEAR(p.value, w.fitted * root, 1e-12 * p.value) << p.name;
      EXPECT_NEAR(p.value, w.truth * root, w.rel_3sigma * w.truth * root)
          << p.name << " (truth " << w.truth * root << ")";
    }
  }
}

TEST(EkfNoise, OutOfRangeFiguresAreClampedAndSaidSo) {
  models::MeasuredImuNoise n;
  models::TriadNoise loud{};
  for (auto& a : loud) {
    a.noise_density = 1.0;  // far above any MEMS part: sigma 10 rad/s at 100 Hz
    a.random_walk = 1e-9;   // far below: q 1e-8
  }
  n.gyro = loud;
  n.accel = loud;
  const auto e = px4_ekf2_noise(n);
  ASSERT_EQ(e.params.size(), 4u);
  EXPECT_TRUE(e.params[0].clamped);
  EXPECT_EQ(e.params[0].value, 0.1);
  EXPECT_NEAR(e.params[0].converted, 10.0, 1e-12);
  const auto notes = ekf_noise_notes(e);
  bool said = false;
  for (const auto& l : notes)
    said = said || l.find("clamped from 10 to the range") != std::string::npos;
  EXPECT_TRUE(said);
  const auto a = ardupilot_ekf3_noise(n);
  EXPECT_TRUE(a.params[2].clamped);  // EK3_GBIAS_P_NSE's minimum is 1e-5
  EXPECT_EQ(a.params[2].value, 0.00001);
}

}  // namespace
}  // namespace plumb::formats
