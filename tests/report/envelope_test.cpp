// Min/max decimation for display: bounded size, extremes and spikes kept, time order.

#include "plumb/report/envelope.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace plumb::report {
namespace {

TEST(Envelope, ShortSeriesComesBackWhole) {
  std::vector<double> t, v;
  for (int i = 0; i < 300; ++i) t.push_back(0.01 * i), v.push_back(std::sin(0.1 * i));
  const Series s = decimate_min_max(t, v, 2000, "x");
  EXPECT_EQ(s.name, "x");
  EXPECT_EQ(s.t_s, t);
  EXPECT_EQ(s.value, v);
}

TEST(Envelope, HoursOfDataKeepEverySpikeWithinTheBudget) {
  // One hour at 200 Hz of noise, with one positive and one negative single-sample spike and
  // a short burst, each far beyond the noise.
  const std::size_t n = 720000;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd;
  EnvelopeDecimator d(2000);
  const std::size_t up = 123457, down = 600001, burst = 400000;
  for (std::size_t i = 0; i < n; ++i) {
    double v = 0.01 * nd(rng);
    if (i == up) v = 5.0;
    if (i == down) v = -4.0;
    if (i >= burst && i < burst + 3) v = 2.5;
    d.add(static_cast<double>(i) / 200.0, v);
  }
  const Series s = d.finish("z");
  ASSERT_EQ(d.samples(), n);
  EXPECT_LE(s.t_s.size(), 2000u);
  EXPECT_GE(s.t_s.size(), 1000u) << "the budget should be mostly used";
  EXPECT_TRUE(std::is_sorted(s.t_s.begin(), s.t_s.end()));
  const auto hi = std::max_element(s.value.begin(), s.value.end());
  const auto lo = std::min_element(s.value.begin(), s.value.end());
  EXPECT_DOUBLE_EQ(*hi, 5.0);
  EXPECT_DOUBLE_EQ(s.t_s[hi - s.value.begin()], up / 200.0);
  EXPECT_DOUBLE_EQ(*lo, -4.0);
  EXPECT_DOUBLE_EQ(s.t_s[lo - s.value.begin()], down / 200.0);
  EXPECT_NE(std::find(s.value.begin(), s.value.end(), 2.5), s.value.end()) << "burst lost";
  // The envelope spans the whole log.
  EXPECT_DOUBLE_EQ(s.t_s.front(), 0.0);
  EXPECT_DOUBLE_EQ(s.t_s.back(), (n - 1) / 200.0);
}

TEST(Envelope, SkipsNonFiniteValues) {
  EnvelopeDecimator d(10);
  d.add(0, 1);
  d.add(1, std::nan(""));
  d.add(2, INFINITY);
  d.add(3, 2);
  const Series s = d.finish("x");
  EXPECT_EQ(d.samples(), 2u);
  EXPECT_EQ(s.value, (std::vector<double>{1, 2}));
}

}  // namespace
}  // namespace plumb::report
