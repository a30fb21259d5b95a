#pragma once
/// @file
/// Decimal text of a double both ways on the logs' hot paths: `write_g9` writes what
/// `printf("%.9g")` and `std::to_chars(..., general, 9)` write, byte for byte, several times
/// faster; `read_plain_decimal` reads the short decimals loggers write (`-0.000160344751`,
/// `3.3108000e+04`) to the same double as any correctly rounding parser, faster than a general one.

#include <cstdint>
#include <cstring>

namespace plumb::io {

/// Room `write_g9` may use.
inline constexpr int kG9Chars = 32;

/// Writes `v` at 9 significant digits in the `%g` style (trailing zeros dropped) to `out`,
/// which has kG9Chars bytes of room; returns the end of what was written.
char* write_g9(char* out, double v);

namespace detail {

// Eight ASCII digits at p, all of them digits: their value; else -1. (Two multiplications
// combine the pairs, then the quads, then the halves.)
inline std::int64_t eight_digits(const char* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  const std::uint64_t d = w - 0x3030303030303030ULL;
  // Every byte in '0'..'9': 0x3_ (so no borrow above), and below 10 (adding 6 stays < 16).
  if ((w & 0xF0F0F0F0F0F0F0F0ULL) != 0x3030303030303030ULL ||
      ((d + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) != 0)
    return -1;
  const std::uint64_t pairs = (d * 10 + (d >> 8)) & 0x00FF00FF00FF00FFULL;
  const std::uint64_t quads = (pairs * 100 + (pairs >> 16)) & 0x0000FFFF0000FFFFULL;
  return static_cast<std::int64_t>((quads * 10000 + (quads >> 32)) & 0xFFFFFFFFULL);
}

}  // namespace detail

namespace detail {

inline constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                    1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                    1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The exponent at e (which is at 'e' or 'E') of a mantissa w with `decimals` digits after its
// point, read into v: the end, or nullptr (read_plain_decimal's rules). Apart, so that the
// plain decimals' path stays as short as it was.
[[gnu::noinline]] inline const char* finish_exponent(const char* e, const char* last,
                                                     std::uint64_t w, long decimals, bool negative,
                                                     double& v) {
  const char* q = e + 1;
  const bool minus = q < last && *q == '-';
  q += q < last && (*q == '-' || *q == '+') ? 1 : 0;
  const char* const first_digit = q;
  long exp10 = 0;
  auto digit = [last](const char* c) {
    return c < last && static_cast<unsigned char>(*c - '0') < 10;
  };
  while (digit(q) && q - first_digit < 4) exp10 = exp10 * 10 + (*q++ - '0');
  if (q == first_digit || digit(q)) return nullptr;
  const long k = (minus ? -exp10 : exp10) - decimals;
  if (k > 22 || k < -22) return nullptr;
  const double x = static_cast<double>(w);
  const double r = k < 0 ? x / kPow10[-k] : x * kPow10[k];
  v = negative ? -r : r;
  return q;
}

}  // namespace detail

/// Reads `[-]digits[.digits][(e|E)[+|-]digits]` (at least one digit each side of a point, at
/// most 19 in the mantissa, 4 in the exponent) at [first, last) into `v`, returning the end of
/// the number; nullptr for any other form or when the value is not the exact product or
/// quotient of two doubles (mantissa above 2^53, a power of ten beyond 10^±22), which a
/// general parser then reads. What it reads is correctly rounded: one IEEE multiplication or
/// division of two exact doubles (Clinger's fast path).
inline const char* read_plain_decimal(const char* first, const char* last, double& v) {
  const char* p = first;
  const bool negative = p < last && *p == '-';
  p += negative ? 1 : 0;
  std::uint64_t w = 0;
  auto digits = [&](const char* q) {
    while (last - q >= 8) {
      const std::int64_t e = detail::eight_digits(q);
      if (e < 0) break;
      w = w * 100000000 + static_cast<std::uint64_t>(e);
      q += 8;
    }
    while (q < last && static_cast<unsigned char>(*q - '0') < 10)
      w = w * 10 + static_cast<unsigned>(*q++ - '0');
    return q;
  };
  const char* const int_end = digits(p);
  const auto int_digits = int_end - p;
  if (int_digits == 0) return nullptr;
  const char* end = int_end;
  long decimals = 0;
  if (int_end != last && *int_end == '.') {
    end = digits(int_end + 1);
    decimals = end - int_end - 1;
    if (decimals == 0) return nullptr;
  }
  if (int_digits + decimals > 19 || w > (std::uint64_t{1} << 53)) return nullptr;
  if (end != last && (*end | 0x20) == 'e')
    return detail::finish_exponent(end, last, w, decimals, negative, v);
  if (decimals > 22) return nullptr;
  const double q = static_cast<double>(w) / detail::kPow10[decimals];
  v = negative ? -q : q;
  return end;
}

}  // namespace plumb::io
