#pragma once
/// @file
/// The chi-square distribution's tails, for the repeatability and drift tests
/// (repeatability.hpp): P(χ²_k ≤ x) = P(k/2, x/2), the regularised lower incomplete gamma
/// function, computed by its series below a + 1 and its continued fraction above (Numerical
/// Recipes, 3rd ed., §6.2).

namespace plumb::history {

/// The regularised lower incomplete gamma function P(a, x) = γ(a, x)/Γ(a), a > 0, x ≥ 0.
double gamma_p(double a, double x);
/// Its complement Q(a, x) = 1 − P(a, x), accurate where it is small.
double gamma_q(double a, double x);

/// P(χ²_dof ≤ x): the chi-square distribution function with `dof` > 0 degrees of freedom.
double chi_square_cdf(double x, double dof);
/// P(χ²_dof > x): the p-value of a chi-square statistic x.
double chi_square_sf(double x, double dof);

}  // namespace plumb::history
