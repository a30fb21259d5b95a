// The repeatability and drift statistics on sessions drawn from a known truth and covariance
// (synthetic_sessions.hpp): their p-values uniform when the covariances are right, flags at
// the rate their threshold says, a step of 5 sigma found and named, understated sigmas
// found. Full calibrations of simulated recordings: simulated_history_test.cpp.

#include "plumb/history/repeatability.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "history/synthetic_sessions.hpp"
#include "plumb/core/error.hpp"

namespace plumb::history {
namespace {

// One device: `sessions` sessions of two groups (3 and 9 components, correlated), each
// session's covariance scaled by its own factor in [0.5, 2] (so the weighting matters).
struct Device {
  std::vector<Session> sessions;
};

Device device(std::uint64_t seed, int sessions, double reported_scale, double step_sigma = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> scale(0.5, 2.0);
  const Eigen::MatrixXd c3 = test::correlated_covariance(3, 1e-3, rng);
  const Eigen::MatrixXd c9 = test::correlated_covariance(9, 2e-3, rng);
  const Eigen::VectorXd t3 = Eigen::Vector3d(0.01, -0.02, 0.005);
  const Eigen::VectorXd t9 = Eigen::VectorXd::LinSpaced(9, 0.9, 1.1);
  Device d;
  for (int i = 0; i < sessions; ++i) {
    const double s = scale(rng);
    Eigen::VectorXd truth3 = t3;
    // The last session's first component moved by step_sigma of that session's sigma.
    if (i == sessions - 1) truth3[0] += step_sigma * s * std::sqrt(c3(0, 0));
    Session session;
    session.id = i + 1;
    session.groups.push_back(test::drawn_group("a", truth3, s * s * c3, reported_scale, rng));
    session.groups.push_back(test::drawn_group("b", t9, s * s * c9, reported_scale, rng));
    d.sessions.push_back(std::move(session));
  }
  return d;
}

// Kolmogorov–Smirnov distance of `p` from the uniform distribution.
double ks_uniform(std::vector<double> p) {
  std::sort(p.begin(), p.end());
  double d = 0;
  const auto n = static_cast<double>(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    d = std::max({d, (static_cast<double>(i) + 1) / n - p[i], p[i] - static_cast<double>(i) / n});
  return d;
}

TEST(Repeatability, PValuesAreUniformWhenTheCovariancesAreRight) {
  std::vector<double> pa, pb;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    const auto r = repeatability(device(seed, 8, 1.0).sessions);
    ASSERT_EQ(r.size(), 2u);
    ASSERT_EQ(r[0].dof, 7 * 3);
    ASSERT_EQ(r[1].dof, 7 * 9);
    pa.push_back(r[0].p_value);
    pb.push_back(r[1].p_value);
  }
  // KS at the 1 % level: 1.63/sqrt(n).
  EXPECT_LT(ks_uniform(pa), 1.63 / std::sqrt(400.0));
  EXPECT_LT(ks_uniform(pb), 1.63 / std::sqrt(400.0));
}

TEST(Repeatability, TwentyDevicesFlagAtTheRateTheThresholdSays) {
  // 20 devices of 8 sessions, two groups each: 40 tests. At alpha the flags are
  // Binomial(40, alpha); the bound is its mean ± 3 standard deviations.
  for (double alpha : {0.05, 0.2, 0.5}) {
    HistoryOptions o;
    o.alpha = alpha;
    int flags = 0;
    for (std::uint64_t seed = 1000; seed < 1020; ++seed)
      for (const auto& g : repeatability(device(seed, 8, 1.0).sessions, o)) flags += !g.consistent;
    const double mean = 40 * alpha, sd = std::sqrt(40 * alpha * (1 - alpha));
    EXPECT_LE(std::abs(flags - mean), 3 * sd) << "alpha " << alpha << ": " << flags << " flags";
  }
}

TEST(Repeatability, SigmasUnderstatedTwiceAreFlagged) {
  // Reported sigmas half the true ones: chi-square about 4 times its dof. At alpha = 0.01
  // a 21-dof group is missed when chi2_21 < 38.9/4, probability 1.2 %: at least 18 of 20
  // (and the 63-dof group, whose miss is below 1e-9, every time).
  int flagged_a = 0, flagged_b = 0;
  for (std::uint64_t seed = 2000; seed < 2020; ++seed) {
    const auto r = repeatability(device(seed, 8, 0.5).sessions);
    flagged_a += !r[0].consistent;
    flagged_b += !r[1].consistent;
  }
  EXPECT_GE(flagged_a, 18);
  EXPECT_EQ(flagged_b, 20);
}

TEST(Repeatability, ScatterAgainstPredictedIsAboutOne) {
  // Equal covariances: each component's sample SD over 8 sessions against the sigma.
  double ratio = 0;
  int n = 0;
  for (std::uint64_t seed = 3000; seed < 3100; ++seed)
    for (const auto& g : repeatability(device(seed, 8, 1.0).sessions))
      for (Eigen::Index k = 0; k < g.scatter.size(); ++k, ++n)
        ratio += g.scatter[k] * g.scatter[k] / (g.predicted[k] * g.predicted[k]);
  // The mean of s²/σ² over 1200 components is 1 with a standard error below 0.05 (s² over 7
  // dof has relative SD sqrt(2/7), shrunk by the weights' spread); bound 4 of those.
  EXPECT_NEAR(ratio / n, 1.0, 0.2);
}

TEST(Drift, AFiveSigmaStepIsFlaggedWithItsParameterNamed) {
  // The 9th session's first component moved by 5 of its sigma: z is N(4.7, 1) against the
  // combined sigma, past drift_z = 3 with probability 0.96. Over 20 devices: at least 16
  // (the mean 19.1 less 3 SD), each naming p0 first.
  int named = 0;
  for (std::uint64_t seed = 4000; seed < 4020; ++seed) {
    const auto d = drift(device(seed, 9, 1.0, 5.0).sessions);
    ASSERT_EQ(d.size(), 8u);
    const GroupDrift& g = d.back().groups.at(0);
    ASSERT_EQ(g.group, "a");
    named += g.drifted && g.moved.at(0).name == "p0" && g.moved[0].z > 0;
  }
  EXPECT_GE(named, 16);
}

TEST(Drift, FalseAlarmsStayNearTheirRate) {
  // No step: a group is flagged when D²'s p < 0.001 or a component's |z| >= 3; for the 3- and
  // 9-component groups about 0.9 % and 2.5 % of sessions (Bonferroni's sums bound them by
  // 0.1 % + k·0.27 %). 100 devices × 7 later sessions: 700 of each.
  int a = 0, b = 0;
  for (std::uint64_t seed = 5000; seed < 5100; ++seed)
    for (const auto& s : drift(device(seed, 8, 1.0).sessions)) {
      a += s.groups.at(0).drifted;
      b += s.groups.at(1).drifted;
    }
  EXPECT_LE(a, 700 * (0.001 + 3 * 0.0027) + 3 * std::sqrt(700 * 0.0091));
  EXPECT_LE(b, 700 * (0.001 + 9 * 0.0027) + 3 * std::sqrt(700 * 0.0253));
}

TEST(UnitSpread, EachParameterOverTheDevicesLatestSessions) {
  // Three devices; each one's latest calibrated session counts (a refused later one not).
  auto session = [](std::int64_t id, double v, double sigma, bool refused = false) {
    Session s;
    s.id = id;
    s.refused = refused;
    if (!refused)
      s.groups.push_back({"a",
                          "u",
                          {"p0"},
                          Eigen::VectorXd::Constant(1, v),
                          Eigen::MatrixXd::Constant(1, 1, sigma * sigma)});
    return s;
  };
  std::vector<DeviceHistory> d(3);
  d[0].sessions = {session(1, 100, 1), session(2, 1, 0.1)};
  d[1].sessions = {session(3, 2, 0.2), session(4, 0, 0, true)};
  d[2].sessions = {session(5, 6, 0.3)};
  const auto spread = unit_spread(d);
  ASSERT_EQ(spread.size(), 1u);
  EXPECT_EQ(spread[0].devices, 3u);
  EXPECT_DOUBLE_EQ(spread[0].mean, 3.0);
  EXPECT_DOUBLE_EQ(spread[0].sd, std::sqrt(7.0));  // (4 + 1 + 9) / 2
  EXPECT_EQ(spread[0].min, 1.0);
  EXPECT_EQ(spread[0].max, 6.0);
  EXPECT_DOUBLE_EQ(spread[0].median_sigma, 0.2);
}

TEST(Repeatability, OptionsOutOfRangeAreAnInputError) {
  HistoryOptions o;
  o.alpha = 1.5;
  EXPECT_THROW(repeatability(device(1, 3, 1.0).sessions, o), InputError);
}

}  // namespace
}  // namespace plumb::history
