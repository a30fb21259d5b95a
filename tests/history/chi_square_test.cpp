// The chi-square tails the repeatability and drift tests take their p-values from, against
// values of mpmath's regularised incomplete gamma (30 digits) and closed forms.

#include "plumb/history/chi_square.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "history/sha256.hpp"

namespace plumb::history {
namespace {

TEST(ChiSquare, MatchesKnownValues) {
  // mpmath.gammainc(k/2, x/2, inf, regularized=True) and its complement.
  EXPECT_NEAR(chi_square_sf(3.841458820694124, 1), 0.05, 1e-13);
  EXPECT_NEAR(chi_square_cdf(100, 100), 0.518808315472043, 1e-12);
  EXPECT_NEAR(chi_square_sf(124.3421134, 100), 0.0500000000252723, 1e-12);
  EXPECT_NEAR(chi_square_sf(60, 10) / 3.62430095206149e-09, 1.0, 1e-10);  // a far tail
  EXPECT_NEAR(chi_square_cdf(0.1, 5) / 1.62316611922615e-04, 1.0, 1e-10);
  EXPECT_NEAR(chi_square_sf(200, 150), 0.00397318597082161, 1e-13);
  EXPECT_NEAR(chi_square_sf(25, 3) / 1.54404982911014e-05, 1.0, 1e-10);
}

TEST(ChiSquare, MatchesItsClosedForms) {
  for (double x : {0.01, 0.5, 1.0, 2.0, 5.0, 20.0, 80.0}) {
    ASSERT_NEAR(chi_square_sf(x, 2), std::exp(-x / 2), 1e-14 + 1e-12 * std::exp(-x / 2)) << x;
    ASSERT_NEAR(chi_square_cdf(x, 1), std::erf(std::sqrt(x / 2)), 1e-14) << x;
    ASSERT_NEAR(chi_square_cdf(x, 7) + chi_square_sf(x, 7), 1.0, 1e-14) << x;
  }
  EXPECT_EQ(chi_square_cdf(0, 3), 0.0);
  EXPECT_EQ(chi_square_sf(0, 3), 1.0);
}

TEST(Sha256, MatchesTheStandardsVectors) {
  // FIPS 180-4's examples, and one input spanning two blocks.
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  Sha256 pieces;
  for (int i = 0; i < 1000; ++i) pieces.update(std::string(1000, 'a'));
  EXPECT_EQ(pieces.hex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace plumb::history
