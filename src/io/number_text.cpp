#include "plumb/io/number_text.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace plumb::io {
namespace {

__extension__ using u128 = unsigned __int128;

constexpr int kDigits = 9;
constexpr std::uint64_t kLow = 100'000'000, kHigh = 1'000'000'000;
// The exact range: 10^(kDigits−1−X) fits beside a 53-bit mantissa in 128 bits for X ≥ −14.
constexpr int kMinExp10 = -14, kMaxExp10 = kDigits - 1;

char* fallback(char* out, double v) {
  return std::to_chars(out, out + kG9Chars, v, std::chars_format::general, kDigits).ptr;
}

constexpr u128 pow10(int k) {
  u128 p = 1;
  for (int i = 0; i < k; ++i) p *= 10;
  return p;
}

// floor(|v|·10^(8−x)) for |v| = m·2^−s, and where the rest lies against one half.
struct Scaled {
  std::uint64_t q;
  bool above, tie, exact;  // rest > 1/2, rest = 1/2, rest = 0
};
Scaled scale(std::uint64_t m, int s, int x) {
  static constexpr auto kPow = [] {
    struct Table {
      u128 p[kDigits - kMinExp10];
    } t{};
    for (int k = 0; k < kDigits - kMinExp10; ++k) t.p[k] = pow10(k);
    return t;
  }();
  const u128 num = static_cast<u128>(m) * kPow.p[kDigits - 1 - x];
  const u128 rest = num & ((u128{1} << s) - 1), half = u128{1} << (s - 1);
  return {static_cast<std::uint64_t>(num >> s), rest > half, rest == half, rest == 0};
}

char* put_exponent(char* p, int x) {
  *p++ = 'e';
  *p++ = x < 0 ? '-' : '+';
  const int a = x < 0 ? -x : x;
  if (a >= 100) *p++ = static_cast<char>('0' + a / 100);
  *p++ = static_cast<char>('0' + a / 10 % 10);
  *p++ = static_cast<char>('0' + a % 10);
  return p;
}

// The kDigits digits of q, two at a time.
void digits_of(std::uint64_t q, char* d) {
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  // Three independent short chains rather than one of four divisions by 100.
  const auto head = static_cast<std::uint32_t>(q / 100'000'000);
  const auto rest = static_cast<std::uint32_t>(q % 100'000'000);
  const std::uint32_t hi = rest / 10'000, lo = rest % 10'000;
  d[0] = static_cast<char>('0' + head);
  std::memcpy(d + 1, kPairs + 2 * (hi / 100), 2);
  std::memcpy(d + 3, kPairs + 2 * (hi % 100), 2);
  std::memcpy(d + 5, kPairs + 2 * (lo / 100), 2);
  std::memcpy(d + 7, kPairs + 2 * (lo % 100), 2);
}

// The digits of q (kDigits of them, the first non-zero) in %g's layout for exponent x. The
// copies are of fixed sizes (the room is kG9Chars); the lengths then say what counts.
char* layout(char* p, std::uint64_t q, int x) {
  char d[2 * kDigits] = {};  // room for the fixed-size copies below to read past the digits
  digits_of(q, d);
  int n = kDigits;
  while (n > 1 && d[n - 1] == '0') --n;
  if (x >= 0 && x < kDigits) {
    std::memcpy(p, d, kDigits);
    std::memcpy(p + x + 2, d + x + 1, kDigits - 1);
    p[x + 1] = '.';
    return p + (n > x + 1 ? n + 1 : x + 1);
  }
  if (x < 0 && x >= -4) {
    std::memcpy(p, "0.0000", 6);
    std::memcpy(p + 1 - x, d, kDigits);
    return p + 1 - x + n;
  }
  p[0] = d[0];
  p[1] = '.';
  std::memcpy(p + 2, d + 1, kDigits - 1);
  return put_exponent(p + (n > 1 ? n + 1 : 1), x);
}

}  // namespace

char* write_g9(char* out, double v) {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  // Zero, subnormals, infinities and NaN, and magnitudes outside the exact range: the library.
  if (biased == 0 || biased == 0x7ff) return fallback(out, v);
  const std::uint64_t m = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1} << 52);
  const int e2 = biased - 1075;  // |v| = m·2^e2
  // 10^x ≤ |v| < 10^(x+1) for x = floor(log10 |v|); from the binary exponent, at most 1 low.
  // (78913 / 2^18 is log10 2 to 6 digits, exact in floor for binary exponents below 2^10.)
  int x = ((e2 + 52) * 78913) >> 18;
  if (x < kMinExp10 || x + 1 > kMaxExp10) return fallback(out, v);
  const Scaled s = scale(m, -e2, x);
  // One digit too many when x was low: that digit joins the rest (selects, not a second
  // product: which case it is follows the data and is not predictable).
  const bool big = s.q >= kHigh;
  const std::uint64_t q10 = s.q / 10;
  const auto r = static_cast<unsigned>(s.q % 10);
  std::uint64_t q = big ? q10 : s.q;
  const bool up = big ? r > 5 || (r == 5 && !s.exact) : s.above;
  const bool tie = big ? r == 5 && s.exact : s.tie;
  x += big ? 1 : 0;
  if (q < kLow || q >= kHigh || tie) return fallback(out, v);  // ties: the library's rule
  q += up ? 1 : 0;
  if (q == kHigh) {
    q = kLow;
    ++x;
  }
  char* p = out;
  *p = '-';
  p += bits >> 63;
  return layout(p, q, x);
}

}  // namespace plumb::io
