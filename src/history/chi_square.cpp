#include "plumb/history/chi_square.hpp"

#include <cmath>
#include <limits>

#include "plumb/core/error.hpp"

namespace plumb::history {
namespace {

constexpr double kEps = 1e-15;
constexpr int kMaxTerms = 10000;

// γ(a, x)/Γ(a) by its series Σ xⁿ/(a(a+1)..(a+n)), for x < a + 1 where it converges fast.
double series_p(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEps) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Γ(a, x)/Γ(a) by its continued fraction (modified Lentz), for x ≥ a + 1.
double fraction_q(double a, double x) {
  constexpr double kTiny = std::numeric_limits<double>::min() / kEps;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxTerms; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double gamma_p(double a, double x) {
  PLUMB_ENSURE(a > 0 && x >= 0, "gamma_p takes a > 0, x >= 0");
  if (x == 0) return 0.0;
  return x < a + 1.0 ? series_p(a, x) : 1.0 - fraction_q(a, x);
}

double gamma_q(double a, double x) {
  PLUMB_ENSURE(a > 0 && x >= 0, "gamma_q takes a > 0, x >= 0");
  if (x == 0) return 1.0;
  return x < a + 1.0 ? 1.0 - series_p(a, x) : fraction_q(a, x);
}

double chi_square_cdf(double x, double dof) { return x <= 0 ? 0.0 : gamma_p(dof / 2, x / 2); }

double chi_square_sf(double x, double dof) { return x <= 0 ? 1.0 : gamma_q(dof / 2, x / 2); }

}  // namespace plumb::history
