// Consistency of the tracking filter over 50 seeded runs: the average normalised estimation
// error squared (NEES) of tilt and both biases (8 dof) against the 95 % χ² bounds. A
// statistical test: the sanitizer stage of .ci/run leaves it out (TrackerConsistency).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "track_truth.hpp"

namespace plumb::track {
namespace {

// χ²_k quantile by Wilson–Hilferty (to ~0.1 % at k in the hundreds).
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

TEST(TrackerConsistency, AverageNeesWithinChiSquareBounds) {
  constexpr int kRuns = 50;
  constexpr int kDof = 8;
  std::vector<double> sum;  // Σ over runs of the NEES at each check
  std::vector<double> times;
  for (int run = 0; run < kRuns; ++run) {
    test::TruthSetup s;
    s.seed = 1000 + static_cast<std::uint64_t>(run);
    s.poses = 8;
    s.still_start_s = 10.0;
    s.hold_s = 3.0;
    s.move_s = 1.5;
    s.check_every = 50;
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
      const double nees = e.dot(P.ldlt().solve(e));
      if (run == 0) {
        sum.push_back(0.0);
        times.push_back(c.t_s);
      }
      ASSERT_LT(j, sum.size());
      sum[j++] += nees;
    }
  }
  const double lo = chi2_quantile(kRuns * kDof, -1.959964) / kRuns;
  const double hi = chi2_quantile(kRuns * kDof, 1.959964) / kRuns;
  std::size_t inside = 0;
  double mean = 0.0;
  for (double v : sum) {
    const double anees = v / kRuns;
    mean += anees;
    if (anees >= lo && anees <= hi) ++inside;
  }
  mean /= static_cast<double>(sum.size());
  std::printf("average NEES %.2f (8 dof; 95 %% bounds [%.2f, %.2f]); %zu of %zu checks inside\n",
              mean, lo, hi, inside, sum.size());
  EXPECT_GE(mean, lo);
  EXPECT_LE(mean, hi);
  // Bounds hold for 95 % of checks of a consistent filter; neighbouring checks are correlated.
  EXPECT_GE(static_cast<double>(inside) / static_cast<double>(sum.size()), 0.8);
}

}  // namespace
}  // namespace plumb::track
