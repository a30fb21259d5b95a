#include "plumb/core/stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace plumb {
namespace {

// The k-th smallest by a full sort: what median and percentile must return.
double sorted_at(std::vector<double> v, std::size_t k) {
  std::sort(v.begin(), v.end());
  return v[k];
}

std::size_t percentile_index(std::size_t n, double p) {
  return static_cast<std::size_t>(std::floor(p * static_cast<double>(n - 1) + 0.5));
}

// Integers within fewer values than there are of them are counted; other values (wide
// integers, fractions, short vectors) partitioned. Either way the same order statistic.
TEST(Stats, MedianAndPercentileAreTheSortedValueOnEveryPath) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 40.0);
  std::uniform_real_distribution<double> wide(-1e9, 1e9);
  for (const std::size_t n : {std::size_t{101}, std::size_t{5000}, std::size_t{51174}}) {
    std::vector<double> counts, fractions, wide_integers;
    for (std::size_t i = 0; i < n; ++i) {
      counts.push_back(std::round(noise(rng)));  // the counting path once n >= 4096
      fractions.push_back(noise(rng));
      wide_integers.push_back(std::round(wide(rng)));
    }
    for (const auto* v : {&counts, &fractions, &wide_integers}) {
      EXPECT_EQ(median(*v), sorted_at(*v, n / 2)) << n;
      for (const double p : {0.0, 0.1, 0.5, 0.9, 1.0})
        EXPECT_EQ(percentile(*v, p), sorted_at(*v, percentile_index(n, p))) << n << " " << p;
    }
    // The median absolute deviation of counts: integers again, counted again.
    std::vector<double> dev;
    const double m = sorted_at(counts, n / 2);
    for (const double x : counts) dev.push_back(std::abs(x - m));
    EXPECT_EQ(median_abs_deviation(counts), sorted_at(dev, n / 2)) << n;
  }
}

TEST(Stats, ANonFiniteValueTakesTheGeneralPath) {
  std::vector<double> v(5000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<double>(i % 100);
  v[17] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(median(v), sorted_at(v, v.size() / 2));
  EXPECT_EQ(percentile(v, 1.0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace plumb
