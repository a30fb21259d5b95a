// Cutting a still interval where it turns: a turn between two holds is cut out, white noise
// alone is never cut; a hold's still core leaves out the slow tails of its turns.

#include "plumb/detect/turn_cut.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace plumb::detect {
namespace {

constexpr double kSigma = 25.0;  // counts a sample, each axis

std::vector<Eigen::Vector3d> noisy(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, kSigma);
  std::vector<Eigen::Vector3d> x(n);
  for (auto& v : x) v = Eigen::Vector3d(nd(rng), nd(rng), 16384.0 + nd(rng));
  return x;
}

// The variance norm of isotropic noise of kSigma: √3·σ².
double level() { return std::sqrt(3.0) * kSigma * kSigma; }

TEST(TurnCut, ATurnBetweenTwoHoldsIsCutOut) {
  // 2 s still, 2 s turning about x at 10 deg/s, 2 s still, at 100 Hz.
  auto x = noisy(600, 3);
  for (std::size_t i = 200; i < 600; ++i) {
    const double angle = std::min<double>(i - 200, 200) * 0.1 * M_PI / 180.0;
    const Eigen::Vector3d g(0, 16384.0 * std::sin(angle), 16384.0 * std::cos(angle));
    x[i] += g - Eigen::Vector3d(0, 0, 16384.0);
  }
  std::vector<SampleRange> turns;
  const auto parts = cut_at_turns(x, {0, 600}, level(), {}, &turns);
  ASSERT_EQ(parts.size(), 2u);
  // Each hold keeps all but the two windows (25 samples each) nearest the turn.
  EXPECT_EQ(parts[0].begin, 0u);
  EXPECT_GE(parts[0].end, 200u - 50u);
  EXPECT_LE(parts[0].end, 200u);
  EXPECT_GE(parts[1].begin, 400u);
  EXPECT_LE(parts[1].begin, 400u + 50u);
  EXPECT_EQ(parts[1].end, 600u);
  ASSERT_EQ(turns.size(), 1u);
  EXPECT_LE(turns[0].begin, 200u);
  EXPECT_GE(turns[0].end, 400u);
}

TEST(TurnCut, WhiteNoiseIsNeverCut) {
  // 20 000 samples at odds of 1e-10 a sample (chi-square, 3 dof, above 50).
  const auto x = noisy(20000, 5);
  const auto parts = cut_at_turns(x, {0, x.size()}, level(), {});
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].begin, 0u);
  EXPECT_EQ(parts[0].end, x.size());
}

// At 0.2 deg/s the step between 0.25 s windows is 14 counts against a limit of 50: the noise
// (7 counts a step an axis) would have to add 5 of its sigma.
TEST(TurnCut, ADriftOfAFifthOfADegreeASecondPasses) {
  auto x = noisy(600, 7);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double angle = static_cast<double>(i) * 0.002 * M_PI / 180.0;  // 0.2 deg/s at 100 Hz
    x[i] += Eigen::Vector3d(0, 16384.0 * std::sin(angle), 16384.0 * (std::cos(angle) - 1));
  }
  EXPECT_EQ(cut_at_turns(x, {0, x.size()}, level(), {}).size(), 1u);
}

// The slow ends of the turns into and out of a hold: 0.5 s at each end easing from 0.8 deg
// (3 deg/s at most), too gentle for the step test at the still threshold 10 (a step of 130
// counts against its limit of 158), lift the spread to 2.4 times the noise's. The core
// drops them and keeps the whole hold between.
TEST(StillCore, TrimsTheSlowTailsOfTheTurnsAndKeepsTheHold) {
  auto x = noisy(400, 11);
  auto tilt = [&](std::size_t i, double deg) {
    const double a = deg * M_PI / 180.0;
    x[i] += Eigen::Vector3d(0, 16384.0 * std::sin(a), 16384.0 * (std::cos(a) - 1));
  };
  for (std::size_t i = 0; i < 50; ++i) tilt(i, 0.016 * std::pow(50.0 - i, 2) / 50.0);
  for (std::size_t i = 350; i < 400; ++i) tilt(i, -0.016 * std::pow(i - 349.0, 2) / 50.0);
  const double noise = 3 * kSigma * kSigma;  // the trace of the noise's covariance
  ASSERT_EQ(cut_at_turns(x, {0, 400}, 10 * level(), {}).size(), 1u);  // no turn seen
  const auto core = still_core(x, {0, 400}, 2 * noise, 50, 2);
  ASSERT_TRUE(core.has_value());
  EXPECT_LE(core->begin, 50u);
  EXPECT_GE(core->end, 350u);
  EXPECT_GT(core->begin + (400 - core->end), 0u);
}

// A slow tumble has no still core: every stretch of half a second turns too far.
TEST(StillCore, ASlowTumbleHasNone) {
  auto x = noisy(400, 13);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = static_cast<double>(i) * 0.05 * M_PI / 180.0;  // 5 deg/s at 100 Hz
    x[i] += Eigen::Vector3d(0, 16384.0 * std::sin(a), 16384.0 * (std::cos(a) - 1));
  }
  EXPECT_FALSE(still_core(x, {0, 400}, 4 * 3 * kSigma * kSigma, 50, 2).has_value());
}

// A hold within the limit comes back whole.
TEST(StillCore, AStillHoldIsKeptWhole) {
  const auto x = noisy(300, 17);
  const auto core = still_core(x, {0, 300}, 4 * 3 * kSigma * kSigma, 50, 2);
  ASSERT_TRUE(core.has_value());
  EXPECT_EQ(core->begin, 0u);
  EXPECT_EQ(core->end, 300u);
}

}  // namespace
}  // namespace plumb::detect
