#include "plumb/detect/static_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "plumb/core/units.hpp"

namespace plumb::detect {
namespace {

std::vector<Eigen::Vector3d> still_samples(double sigma, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector3d> x;
  for (int i = 0; i < n; ++i)
    x.emplace_back(0.02 + noise(rng), -0.01 + noise(rng), 1.0 + noise(rng));
  return x;
}

// White noise: the mean is short of the samples by about σ²/g² only (here 1e-6), and the
// spread is noise (smoothness near 1, within a few 1/√n).
TEST(Stillness, WhiteNoiseIsStill) {
  const auto x = still_samples(1e-3, 400, 1);
  const Stillness s = stillness(x, {0, x.size()});
  EXPECT_LT(s.shortfall, 1e-5);
  EXPECT_NEAR(s.smoothness, 1.0, 0.3);
  EXPECT_FALSE(s.moving());
}

// Noisier than any MEMS still (σ = 0.03 g): the mean is short by ~1e-3, but the spread is
// still white; not moving.
TEST(Stillness, LargeWhiteNoiseIsStillNotMoving) {
  const auto x = still_samples(3e-2, 400, 2);
  EXPECT_FALSE(stillness(x, {0, x.size()}).moving());
}

// A vector turning at 20 deg/s for 2 s at 100 Hz: the mean is short by ~ θ²/24 (2 %), the
// spread is a slow motion; moving.
TEST(Stillness, ASlowTurnIsMoving) {
  auto x = still_samples(1e-3, 200, 3);
  for (int i = 0; i < 200; ++i) {
    const double angle = 20.0 * kPi / 180.0 * i / 100.0;
    x[i] = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()) * x[i];
  }
  const Stillness s = stillness(x, {0, x.size()});
  EXPECT_GT(s.shortfall, 0.01);
  EXPECT_GT(s.smoothness, 100.0);
  EXPECT_TRUE(s.moving());
}

TEST(Stillness, AQuantisedConstantPoseIsStill) {
  const std::vector<Eigen::Vector3d> x(50, Eigen::Vector3d(12, -40, 16400));
  EXPECT_FALSE(stillness(x, {0, x.size()}).moving());
}

TEST(WindowedMean, MatchesTheDirectMeanAwayFromTheEnds) {
  const auto x = still_samples(1.0, 50, 4);
  const auto m = windowed_mean(x, 5);
  Eigen::Vector3d direct = Eigen::Vector3d::Zero();
  for (int i = 8; i <= 12; ++i) direct += x[i];
  EXPECT_LT((m[10] - direct / 5.0).norm(), 1e-12);
}

// The norm of the per-axis variance of the window about sample i (`half` samples a side, cut at
// the ends), in two passes: the mean, then the squares about it.
double direct_variance_norm(const std::vector<Eigen::Vector3d>& x, std::size_t i,
                            std::size_t half) {
  const std::size_t a = i >= half ? i - half : 0, b = std::min(x.size(), i + half + 1);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), var = Eigen::Vector3d::Zero();
  for (std::size_t j = a; j < b; ++j) mean += x[j];
  mean /= static_cast<double>(b - a);
  for (std::size_t j = a; j < b; ++j) var += (x[j] - mean).cwiseAbs2();
  return (var / static_cast<double>(b - a - 1)).norm();
}

// The slid window sums against a direct two-pass variance of every window (the ends' shorter
// windows included), on raw counts far from zero with steps between poses, where a plain
// running sum would lose the small variances to cancellation.
TEST(WindowedVariance, MatchesTheDirectVarianceOfEveryWindow) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 3.0);
  std::vector<Eigen::Vector3d> x;
  for (int i = 0; i < 3000; ++i) {
    const double level = 33000.0 + 16000.0 * ((i / 500) % 3);
    x.emplace_back(level + noise(rng), -level + noise(rng), 0.5 * level + noise(rng));
  }
  const std::size_t window = 41, half = window / 2;
  const auto v = windowed_variance_norm(x, window);
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double direct = direct_variance_norm(x, i, half);
    worst = std::max(worst, std::abs(v[i] - direct) / direct);
  }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace plumb::detect
