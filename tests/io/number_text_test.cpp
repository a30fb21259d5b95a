// write_g9 against the library's own %.9g (std::to_chars at precision 9): the same bytes for
// every double, at the magnitudes a corrected log holds and at the edges of its fast path.
// read_plain_decimal against strtod (correctly rounded): the same double and the same end
// for every form it takes, and the forms it leaves to a general parser left.

#include "plumb/io/number_text.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// The same double as strtod, and the same end, for what it reads; 0 returned for the rest.
int read_differs(const std::string& s, int& read) {
  double a = 0;
  const char* e = read_plain_decimal(s.data(), s.data() + s.size(), a);
  if (e == nullptr) return 0;
  ++read;
  char* end = nullptr;
  const double b = std::strtod(s.c_str(), &end);
  const bool same = end == e && std::memcmp(&a, &b, sizeof a) == 0;
  if (!same) ADD_FAILURE() << "'" << s << "': " << a << " vs " << b;
  return same ? 0 : 1;
}

TEST(ReadPlainDecimal, ReadsAsStrtodDoes) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> e(-12, 10), prec(0, 20), len(1, 24);
  int differ = 0, read = 0;
  char buf[64];
  for (int i = 0; i < 100000 && differ < 5; ++i) {
    const double v = u(rng) * std::pow(10.0, e(rng));
    const char* const format = i % 3 == 0 ? "%.*f" : i % 3 == 1 ? "%.*g" : "%.*e";
    std::snprintf(buf, sizeof buf, format, prec(rng), v);
    differ += read_differs(buf, read) + read_differs(std::string(buf) + ",1.5", read);
  }
  const char kAlphabet[] = "0123456789.-eE+ ,";  // any string a number might be cut from
  for (int i = 0; i < 100000 && differ < 5; ++i) {
    std::string s;
    for (int k = len(rng); k > 0; --k) s += kAlphabet[rng() % (sizeof kAlphabet - 1)];
    differ += read_differs(s, read);
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(read, 100000);
}

TEST(ReadPlainDecimal, LeavesOtherFormsToTheGeneralParser) {
  double v = 0;
  auto takes = [&v](const char* s) {
    return read_plain_decimal(s, s + std::strlen(s), v) != nullptr;
  };
  EXPECT_TRUE(takes("-0.000160344751") && v == -0.000160344751);
  EXPECT_TRUE(takes("9007199254740992") && v == 9007199254740992.0);  // 2^53: exact
  EXPECT_TRUE(takes("-0.0") && std::signbit(v));
  EXPECT_TRUE(takes("3.3108000e+04") && v == 33108.0);  // imu_tk's and MATLAB's dumps
  EXPECT_TRUE(takes("1e5") && v == 1e5);
  EXPECT_TRUE(takes("-1.5E-3") && v == -1.5e-3);
  EXPECT_TRUE(takes("2.5e-21") && v == 2.5e-21);  // 25 / 10^22
  for (const char* s :
       {"9007199254740993", "12345678901234567890", ".5", "1.", "-", "+1", "inf", "nan", " 1",
        "0.12345678901234567890123", "1e", "1e+", "1.5e-", "1e00001", "1e23", "1.5e-22", "1e400"})
    EXPECT_FALSE(takes(s)) << s;
}

}  // namespace
}  // namespace plumb::io
