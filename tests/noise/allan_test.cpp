// Overlapping Allan deviation: the estimator against its definition, white noise against
// theory, cancellation over hours with a large offset, and gaps.

#include "plumb/noise/allan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "plumb/core/error.hpp"

namespace plumb::noise {
namespace {

// The definition, written plainly: cluster averages, then half the mean squared difference of
// averages m apart (every overlapping pair).
double adev_by_definition(const std::vector<double>& y, std::size_t m) {
  const std::size_t n = y.size();
  std::vector<double> avg(n - m + 1);
  for (std::size_t k = 0; k + m <= n; ++k) {
    double s = 0;
    for (std::size_t i = 0; i < m; ++i) s += y[k + i];
    avg[k] = s / static_cast<double>(m);
  }
  double s = 0;
  std::size_t terms = 0;
  for (std::size_t k = 0; k + 2 * m <= n; ++k, ++terms) {
    const double d = avg[k + m] - avg[k];
    s += d * d;
  }
  return std::sqrt(s / (2.0 * static_cast<double>(terms)));
}

TEST(Allan, MatchesTheDefinitionOnEveryClusterSize) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  std::vector<double> y(3000);
  double walk = 0;
  for (auto& v : y) {
    walk += 0.05 * nd(rng);
    v = 5.0 + nd(rng) + walk;
  }
  AllanAccumulator acc(1);
  for (const double& v : y) acc.add(&v);
  const std::vector<std::size_t> ms = {1, 2, 3, 7, 10, 33, 100, 299, 1000, 1500};
  const auto curve = acc.compute_at(50.0, ms).front();
  ASSERT_EQ(curve.points.size(), ms.size());
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const auto& p = curve.points[i];
    ASSERT_EQ(p.m, ms[i]);
    EXPECT_NEAR(p.tau_s, static_cast<double>(ms[i]) / 50.0, 1e-12);
    EXPECT_NEAR(p.adev, adev_by_definition(y, ms[i]), 1e-10 * adev_by_definition(y, ms[i]))
        << "m = " << ms[i];
    EXPECT_EQ(p.terms, y.size() - 2 * ms[i] + 1);
    EXPECT_DOUBLE_EQ(p.clusters, static_cast<double>(y.size() / ms[i]));
    EXPECT_LT(p.adev_lo, p.adev);
    EXPECT_GT(p.adev_hi, p.adev);
  }
}

TEST(Allan, LogGridHasTenPerDecadeUpToATenthOfTheRecord) {
  const auto m = log_spaced_cluster_sizes(100000, 10);
  EXPECT_EQ(m.front(), 1u);
  EXPECT_EQ(m.back(), 100000u);
  for (std::size_t i = 1; i < m.size(); ++i) ASSERT_GT(m[i], m[i - 1]);
  // 1, 2, 3, 4, 5, 6, 8 below ten (1.26 and 1.58 round to 1 and 2), then all 10 per decade.
  EXPECT_EQ(m.size(), 7u + 40u + 1u);
  AllanAccumulator acc(1);
  for (int i = 0; i < 5000; ++i) {
    const double v = i % 7;
    acc.add(&v);
  }
  EXPECT_EQ(acc.compute(100.0).front().points.back().m, 500u);
}

TEST(Allan, WhiteNoiseFollowsSigmaOverRootTauRateWithinItsConfidence) {
  // σ(τ) = σ/√(τ·rate) = σ/√m for white noise of per-sample deviation σ. Each point is
  // tested against its own 99.9 % interval from the edf; 40 correlated points at that level
  // should all pass with a fixed seed (and do for seeds 1..20).
  const double sigma = 0.7, rate = 100.0;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd(0.0, sigma);
  AllanAccumulator acc(1);
  for (int i = 0; i < 400000; ++i) {
    const double v = nd(rng);
    acc.add(&v);
  }
  const auto curve = acc.compute(rate).front();
  ASSERT_GT(curve.points.size(), 40u);
  for (const auto& p : curve.points) {
    const double truth = sigma / std::sqrt(p.tau_s * rate);
    double lo, hi;
    adev_interval(p.adev, p.edf, 0.999, lo, hi);
    ASSERT_LE(lo, truth) << "tau " << p.tau_s << " adev " << p.adev << " edf " << p.edf;
    ASSERT_GE(hi, truth) << "tau " << p.tau_s << " adev " << p.adev << " edf " << p.edf;
  }
  // At m = 1 the edf is about 2N/3: the estimate is then within 0.5 %.
  EXPECT_NEAR(curve.points.front().adev, sigma, 0.005 * sigma);
}

TEST(Allan, ChiSquareQuantilesAreCloseToTheTables) {
  EXPECT_NEAR(chi2_quantile(0.975, 10), 20.483, 0.1);
  EXPECT_NEAR(chi2_quantile(0.025, 10), 3.247, 0.05);
  EXPECT_NEAR(chi2_quantile(0.5, 100), 99.334, 0.05);
}

TEST(Allan, LargeOffsetOverTenHoursLosesNothingToCancellation) {
  // A quiet channel (σ = 0.01 count) on a 32768-count offset, ten hours at 200 Hz: S_k reaches
  // 2.4e11, where a plain double running sum rounds by ~3e-5 per step, a third of a percent of
  // the second differences at m = 1. With the offset removed and a long double running sum the
  // curve equals that of the same noise without the offset to 1e-9.
  const std::size_t n = 10 * 3600 * 200;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd(0.0, 0.01);
  AllanAccumulator with(1), without(1);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = nd(rng);
    const double y = 32768.0 + x;
    without.add(&x);
    with.add(&y);
  }
  const std::vector<std::size_t> ms = {1, 10, 1000, 100000, 720000};
  const auto a = with.compute_at(200.0, ms).front();
  const auto b = without.compute_at(200.0, ms).front();
  ASSERT_EQ(a.points.size(), ms.size());
  for (std::size_t i = 0; i < ms.size(); ++i) {
    // 32768 + x is itself rounded to double (2^-38 ≈ 4e-12 absolute): that, not the sums,
    // bounds the agreement at m = 1 (σ 0.01 → 1e-9 relative).
    EXPECT_NEAR(a.points[i].adev / b.points[i].adev, 1.0, 1e-8) << "m = " << ms[i];
  }
  EXPECT_NEAR(a.points[0].adev, 0.01, 0.01 * 0.002);
  EXPECT_NEAR(with.mean(0), 32768.0, 1e-3);
}

TEST(Allan, BreaksKeepClustersOffTheGapAndPoolThePieces) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> nd;
  AllanAccumulator joined(1), split(1);
  for (int piece = 0; piece < 2; ++piece) {
    for (int i = 0; i < 50000; ++i) {
      const double v = nd(rng) + (piece == 1 ? 1000.0 : 0.0);  // a step across the gap
      joined.add(&v);
      split.add(&v);
    }
    split.break_segment();
  }
  EXPECT_EQ(split.segments(), 2u);
  EXPECT_EQ(split.longest_segment(), 50000u);
  const auto a = split.compute(100.0).front();
  const auto b = joined.compute(100.0).front();
  // Without the break the step dominates at long τ; with it the curve stays white.
  const auto& last = a.points.back();
  EXPECT_EQ(last.m, 5000u);  // a tenth of the longest piece
  EXPECT_NEAR(last.adev, 1.0 / std::sqrt(5000.0), 0.5 / std::sqrt(5000.0));
  EXPECT_GT(b.points.back().adev, 10.0);
  EXPECT_DOUBLE_EQ(last.clusters, 20.0);
}

TEST(Allan, MemoryIsEightBytesAChannelASample) {
  AllanAccumulator acc(6);
  const double v[6] = {1, 2, 3, 4, 5, 6};
  for (int i = 0; i < 1000000; ++i) acc.add(v);
  EXPECT_LE(acc.bytes(), (1000000 + 65536) * 6 * sizeof(double));
  EXPECT_NEAR(acc.mean(3), 4.0, 1e-12);
}

TEST(Allan, TooShortIsADataError) {
  AllanAccumulator acc(1);
  for (int i = 0; i < 10; ++i) {
    const double v = i;
    acc.add(&v);
  }
  EXPECT_THROW((void)acc.compute(100.0), DataError);
}

}  // namespace
}  // namespace plumb::noise
