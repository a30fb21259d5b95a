// write_g9 against the library's own %.9g (std::to_chars at precision 9): the same bytes for
// every double, at the magnitudes a corrected log holds and at the edges of its fast path.

#include "plumb/io/number_text.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace plumb::io {
namespace {

std::string g9(double v) {
  char b[kG9Chars];
  return {b, write_g9(b, v)};
}

std::string library(double v) {
  char b[kG9Chars];
  return {b, std::to_chars(b, b + kG9Chars, v, std::chars_format::general, 9).ptr};
}

TEST(WriteG9, MatchesTheLibraryOnRandomValuesOfEveryMagnitude) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> e(-20, 12);
  int differ = 0;
  for (int i = 0; i < 200000; ++i) {
    const double v = u(rng) * std::pow(10.0, e(rng));
    if (g9(v) != library(v) && ++differ < 5) ADD_FAILURE() << g9(v) << " vs " << library(v);
  }
  for (int i = 0; i < 50000; ++i) {  // any bit pattern: NaNs, subnormals, huge
    const double v = std::bit_cast<double>(rng());
    if (g9(v) != library(v) && ++differ < 5) ADD_FAILURE() << g9(v) << " vs " << library(v);
  }
  EXPECT_EQ(differ, 0);
}

TEST(WriteG9, MatchesTheLibraryAtTheEdges) {
  // Powers of ten and their neighbours (where the exponent changes), values that round up
  // to the next power, exact ties (round half to even), the style's switch at 1e-5 and 1e9.
  for (int k = -20; k <= 12; ++k) {
    const double p = std::pow(10.0, k);
    for (const double v : {p, std::nextafter(p, 0.0), std::nextafter(p, 1e300), 9.9999999995 * p,
                           9.99999999949 * p, -p, 1.5 * p, 1.0000000005 * p})
      EXPECT_EQ(g9(v), library(v)) << v;
  }
  for (const double v :
       {0.0, -0.0, 1234567.125, 1234567.375, 0.5, 2.5e-5, 1e-5, 9.99999999e-5, 123456789.0,
        999999999.5, 1e15, std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max()})
    EXPECT_EQ(g9(v), library(v)) << v;
  EXPECT_EQ(g9(1234567.125), "1234567.12");  // the tie to even, as printf writes it
  EXPECT_EQ(g9(-0.000368554688), "-0.000368554688");
  EXPECT_EQ(g9(6.142578125e-05), "6.14257812e-05");
}

}  // namespace
}  // namespace plumb::io
