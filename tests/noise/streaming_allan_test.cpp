// The bounded-memory Allan deviation against the in-memory one: exact below 2·kFine, within
// the in-memory estimate's confidence beyond (the strided estimator of the block-averaged
// series), the same breaks, and memory that does not grow with the stream.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/noise/allan.hpp"

namespace plumb::noise {
namespace {

// White rate noise plus a random walk of the bias, on two channels of different size: both
// the τ^-1/2 and the τ^+1/2 parts of a curve.
struct Feed {
  std::mt19937_64 rng{11};
  std::normal_distribution<double> nd;
  double walk[2] = {0, 0};
  void next(double* v) {
    for (int c = 0; c < 2; ++c) {
      walk[c] += (c == 0 ? 2e-4 : 5e-5) * nd(rng);
      v[c] = (c == 0 ? 9.81 : -0.02) + walk[c] + (c == 0 ? 0.01 : 0.003) * nd(rng);
    }
  }
};

struct Both {
  AllanAccumulator full{2};
  StreamingAllan streamed{2, 10};
  void add(const double* v) {
    full.add(v);
    streamed.add(v);
  }
  void brk() {
    full.break_segment();
    streamed.break_segment();
  }
};

// Each streamed point against the in-memory estimate at the same cluster size.
void expect_close(const Both& b, double rate, std::size_t exact_below) {
  const auto s = b.streamed.compute(rate);
  ASSERT_EQ(s.size(), 2u);
  std::vector<std::size_t> ms;
  for (const auto& p : s[0].points) ms.push_back(p.m);
  ASSERT_GT(ms.size(), 20u);
  const auto f = b.full.compute_at(rate, ms, AllanOptions{}.confidence);
  for (int c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < ms.size(); ++i) {
      const auto& ps = s[c].points[i];
      const auto& pf = f[c].points[i];
      ASSERT_EQ(ps.m, pf.m);
      if (ps.m < exact_below) {
        EXPECT_NEAR(ps.adev, pf.adev, 1e-9 * pf.adev) << "m = " << ps.m;
        EXPECT_EQ(ps.terms, pf.terms);
      } else {
        EXPECT_GE(ps.adev, pf.adev_lo) << "channel " << c << ", m = " << ps.m;
        EXPECT_LE(ps.adev, pf.adev_hi) << "channel " << c << ", m = " << ps.m;
        EXPECT_NEAR(ps.edf / pf.edf, 1.0, 0.1) << "m = " << ps.m;
      }
    }
}

TEST(StreamingAllan, ExactBelowTheFineRangeAndWithinConfidenceBeyond) {
  Both b;
  Feed feed;
  double v[2];
  for (int i = 0; i < (1 << 20); ++i) {
    feed.next(v);
    b.add(v);
  }
  expect_close(b, 100.0, 2 * StreamingAllan::kFine);
  EXPECT_EQ(b.streamed.size(), b.full.size());
  EXPECT_NEAR(b.streamed.mean(0), b.full.mean(0), 1e-12);
}

TEST(StreamingAllan, BreaksMatchTheInMemoryStretches) {
  Both b;
  Feed feed;
  double v[2];
  for (const int len : {300000, 17, 200000, 5000}) {
    for (int i = 0; i < len; ++i) {
      feed.next(v);
      b.add(v);
    }
    b.brk();
  }
  EXPECT_EQ(b.streamed.segments(), b.full.segments());
  EXPECT_EQ(b.streamed.longest_segment(), b.full.longest_segment());
  expect_close(b, 100.0, 2 * StreamingAllan::kFine);
}

// Six channels (an IMU: the inlined copies), stretches that end just before, at and after
// the finest level's batches (2048 sums), and curves asked for mid-stream (the sums not yet
// batched are counted, and asking changes nothing after): the exact range as the in-memory
// sum, term for term.
TEST(StreamingAllan, SixChannelsAcrossBatchesBreaksAndEarlyCurves) {
  AllanAccumulator full(6);
  StreamingAllan streamed(6, 10);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  double v[6];
  auto check = [&] {
    const auto s = streamed.compute(200.0);
    std::vector<std::size_t> ms;
    for (const auto& p : s[0].points)
      if (p.m < 2 * StreamingAllan::kFine) ms.push_back(p.m);
    ASSERT_GT(ms.size(), 15u);
    const auto f = full.compute_at(200.0, ms, AllanOptions{}.confidence);
    for (int c = 0; c < 6; ++c)
      for (std::size_t i = 0; i < ms.size(); ++i) {
        EXPECT_NEAR(s[c].points[i].adev, f[c].points[i].adev, 1e-12 * f[c].points[i].adev)
            << "channel " << c << ", m = " << ms[i];
        EXPECT_EQ(s[c].points[i].terms, f[c].points[i].terms);
      }
  };
  for (const int len : {2047, 2048, 2049, 6000, 300, 4097}) {
    for (int i = 0; i < len; ++i) {
      for (int c = 0; c < 6; ++c) v[c] = (c < 3 ? 9.8 * (c == 2) : 0.01) + 0.01 * (c + 1) * nd(rng);
      full.add(v);
      streamed.add(v);
    }
    check();
    full.break_segment();
    streamed.break_segment();
  }
  EXPECT_EQ(streamed.segments(), 6u);
  EXPECT_NEAR(streamed.mean(2), full.mean(2), 1e-12);
}

TEST(StreamingAllan, MemoryDoesNotGrowWithTheStream) {
  StreamingAllan a(6, 10);
  double v[6] = {0, 0, 0, 0, 0, 0};
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd;
  std::size_t at_4m = 0;
  for (std::size_t i = 1; i <= (std::size_t{1} << 22); ++i) {
    for (double& x : v) x = nd(rng);
    a.add(v);
    if (i == (std::size_t{1} << 20)) at_4m = a.bytes();
  }
  // Two more levels (×4 the length) cost two rings more: a few hundred kB, not 8 bytes a sample.
  EXPECT_LT(a.bytes(), 2u << 20);
  EXPECT_LT(a.bytes() - at_4m, 2 * (512 * 6 * 8 + 4096));
}

TEST(StreamingAllan, TooShortIsADataError) {
  StreamingAllan a(1, 10);
  const double v = 1.0;
  for (int i = 0; i < 5; ++i) a.add(&v);
  EXPECT_THROW((void)a.compute(100.0), DataError);
}

}  // namespace
}  // namespace plumb::noise
