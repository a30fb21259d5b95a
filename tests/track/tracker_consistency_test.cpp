// Consistency of the tracking filter over seeded runs: the average normalised estimation
// error squared (NEES) of tilt and both biases (8 dof), and of each alone, against the 95 %
// χ² bounds, on the grade and rate its defaults were tuned on, on two they were not, and with
// its noise misstated; a table over grades, rates and accelerometer-bias priors.
// Statistical tests: the sanitizer stage of .ci/run leaves them out (TrackerConsistency).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <tuple>
#include <utility>
#include <vector>

#include "track_truth.hpp"

namespace plumb::track {
namespace {

// χ²_k quantile by Wilson–Hilferty (to ~0.1 % at k in the hundreds).
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

constexpr int kDof = 8;

// The average NEES of tilt and both biases at each check over `runs` seeded runs of `base`.
struct Nees {
  double mean = 0.0;  ///< over the checks
  /// Of tilt (2 dof), gyroscope bias (3), accelerometer bias (3), each against its own block
  /// of the covariance: which states are overconfident.
  double tilt = 0.0, gyro_bias = 0.0, accel_bias = 0.0;
  double inside = 0.0;  ///< fraction of checks within the 95 % bounds
  double lo = 0.0, hi = 0.0;
  int runs = 0;
  /// The 95 % bounds of an average over `runs` of a `dof`-dof NEES.
  [[nodiscard]] std::pair<double, double> bounds(int dof) const {
    return {chi2_quantile(runs * dof, -1.959964) / runs,
            chi2_quantile(runs * dof, 1.959964) / runs};
  }
};

Nees average_nees(const test::TruthSetup& base, int runs, std::uint64_t first_seed) {
  std::vector<double> sum;  // Σ over runs of the NEES at each check
  Nees n;
  std::size_t parts = 0;
  for (int run = 0; run < runs; ++run) {
    test::TruthSetup s = base;
    s.seed = first_seed + static_cast<std::uint64_t>(run);
    const test::TruthRun r = test::run_truth(s);
    std::size_t j = 0;
    for (const auto& c : r.checks) {
      if (c.t_s < 5.0) continue;
      // Tilt (world x, y) and the six biases: the heading is not observed without a
      // magnetometer and is left out of the error.
      Eigen::Matrix<double, kDof, 1> e;
      e << c.error.segment<2>(0), c.error.segment<6>(3);
      Eigen::Matrix<double, kDof, kDof> P;
      const int idx[kDof] = {0, 1, 3, 4, 5, 6, 7, 8};
      for (int a = 0; a < kDof; ++a)
        for (int b = 0; b < kDof; ++b) P(a, b) = c.P(idx[a], idx[b]);
      if (run == 0) sum.push_back(0.0);
      if (j >= sum.size()) break;  // counted below
      sum[j++] += e.dot(P.ldlt().solve(e));
      n.tilt += e.head<2>().dot(P.topLeftCorner<2, 2>().ldlt().solve(e.head<2>()));
      n.gyro_bias += e.segment<3>(2).dot(P.block<3, 3>(2, 2).ldlt().solve(e.segment<3>(2)));
      n.accel_bias += e.tail<3>().dot(P.bottomRightCorner<3, 3>().ldlt().solve(e.tail<3>()));
      ++parts;
    }
    // Every run has the first one's checks: the average at a check is over all runs.
    EXPECT_EQ(j, sum.size()) << "run " << run;
  }
  n.tilt /= static_cast<double>(parts);
  n.gyro_bias /= static_cast<double>(parts);
  n.accel_bias /= static_cast<double>(parts);
  n.runs = runs;
  std::tie(n.lo, n.hi) = n.bounds(kDof);
  std::size_t inside = 0;
  for (double v : sum) {
    const double anees = v / runs;
    n.mean += anees;
    if (anees >= n.lo && anees <= n.hi) ++inside;
  }
  n.mean /= static_cast<double>(sum.size());
  n.inside = static_cast<double>(inside) / static_cast<double>(sum.size());
  return n;
}

// The accelerometer-bias sigma the simulated calibrations report [m/s²]: the filter's prior
// then, and the truth is drawn from it (test::TruthSetup).
constexpr double kCalibratedAccelBiasSigma = 0.01;

test::TruthSetup short_protocol() {
  test::TruthSetup s;
  s.poses = 8;
  s.still_start_s = 10.0;
  s.hold_s = 3.0;
  s.move_s = 1.5;
  s.check_every = 50;
  // The calibration reports its accelerometer bias's sigma (the filter's prior; the truth is
  // drawn from it): without one the 0.1 m/s² default prior leaves the bias overconfident.
  s.calibration_accel_bias_sigma = kCalibratedAccelBiasSigma;
  return s;
}

void expect_consistent(const Nees& n, const char* what) {
  std::printf(
      "%s: average NEES %.2f (8 dof; 95 %% bounds [%.2f, %.2f]); %.0f %% of checks "
      "inside\n",
      what, n.mean, n.lo, n.hi, 100 * n.inside);
  EXPECT_GE(n.mean, n.lo) << what;
  EXPECT_LE(n.mean, n.hi) << what;
  // Bounds hold for 95 % of checks of a consistent filter; neighbouring checks are correlated.
  EXPECT_GE(n.inside, 0.8) << what;
  // And each block alone, so one overconfident state cannot hide behind another's caution.
  const auto [lo2, hi2] = n.bounds(2);
  const auto [lo3, hi3] = n.bounds(3);
  std::printf("  tilt %.2f [%.2f, %.2f], gyro bias %.2f and accel bias %.2f [%.2f, %.2f]\n", n.tilt,
              lo2, hi2, n.gyro_bias, n.accel_bias, lo3, hi3);
  EXPECT_GE(n.tilt, lo2) << what;
  EXPECT_LE(n.tilt, hi2) << what;
  EXPECT_GE(n.gyro_bias, lo3) << what;
  EXPECT_LE(n.gyro_bias, hi3) << what;
  EXPECT_GE(n.accel_bias, lo3) << what;
  EXPECT_LE(n.accel_bias, hi3) << what;
}

TEST(TrackerConsistency, AverageNeesWithinChiSquareBounds) {
  expect_consistent(average_nees(short_protocol(), 50, 1000), "the default grade, 100 Hz");
}

// A grade and rate the defaults were not tuned on: the default noise and walks times `k`.
test::TruthSetup off_grade(double rate_hz, double k, double calibration_accel_sigma) {
  test::TruthSetup s = short_protocol();
  s.rate_hz = rate_hz;
  s.check_every = static_cast<std::size_t>(rate_hz / 2);  // every 0.5 s, as at 100 Hz
  s.options.gyro_noise_density *= k;
  s.options.gyro_random_walk *= k;
  s.options.accel_noise_density *= k;
  s.options.accel_random_walk *= k;
  s.calibration_accel_bias_sigma = calibration_accel_sigma;
  return s;
}

// Told its own figures and given a calibration that reports its accelerometer bias's sigma,
// the filter is as consistent off the grade its defaults were tuned on: both 95 % bounds.
TEST(TrackerConsistency, ConsistentAtTwiceTheNoiseAnd200Hz) {
  expect_consistent(average_nees(off_grade(200.0, 2.0, kCalibratedAccelBiasSigma), 30, 7000),
                    "2x the noise, 200 Hz, calibrated accelerometer bias");
}

TEST(TrackerConsistency, ConsistentAtFiveTimesTheNoiseAnd100Hz) {
  expect_consistent(average_nees(off_grade(100.0, 5.0, kCalibratedAccelBiasSigma), 30, 8000),
                    "5x the noise, 100 Hz, calibrated accelerometer bias");
}

// Not a pass or fail but the tables of docs/track.md, "Consistency off the tuned grade" (run
// with --gtest_also_run_disabled_tests): the average NEES over grades (the default noise and
// walks times 1, 2, 5) and rates, and of tilt and each bias alone, 20 seeds; with the default
// accelerometer-bias prior (no sigma in the calibration) and with a calibration's 0.01 m/s².
TEST(TrackerConsistency, DISABLED_NeesAcrossGradesAndRates) {
  for (double cal_sigma : {0.0, kCalibratedAccelBiasSigma})
    for (double rate : {100.0, 200.0, 400.0})
      for (double k : {1.0, 2.0, 5.0}) {
        const Nees n = average_nees(off_grade(rate, k, cal_sigma), 20, 3000);
        std::printf(
            "accel bias prior %s, %g Hz, %gx the noise: average NEES %.2f (bounds [%.2f, "
            "%.2f]), %.0f %% inside; tilt %.2f of 2, gyro bias %.2f of 3, accel bias %.2f of 3\n",
            cal_sigma > 0 ? "0.01 (calibration)" : "0.1 (default)", rate, k, n.mean, n.lo, n.hi,
            100 * n.inside, n.tilt, n.gyro_bias, n.accel_bias);
      }
}

// Told half its noise the filter trusts itself too much (NEES above the bounds); told twice
// it, too little (below them).
TEST(TrackerConsistency, MisstatedNoiseMovesTheNeesOutOfItsBounds) {
  test::TruthSetup s = short_protocol();
  s.filter_noise_scale = 0.5;
  const Nees low = average_nees(s, 20, 5000);
  s.filter_noise_scale = 2.0;
  const Nees high = average_nees(s, 20, 5000);
  std::printf("noise told x0.5: average NEES %.2f; x2: %.2f (95 %% bounds [%.2f, %.2f])\n",
              low.mean, high.mean, low.lo, low.hi);
  EXPECT_GT(low.mean, low.hi);
  EXPECT_LT(high.mean, high.lo);
}

}  // namespace
}  // namespace plumb::track
