#pragma once
/// @file
/// Small statistics shared across plumb: one median, one MAD, one percentile, one RMS.

#include <cstddef>
#include <vector>

namespace plumb {

/// Root mean square of `v` (0 for an empty vector).
double rms(const std::vector<double>& v);

/// The median of `v` (the upper of the two middle values for an even count, as
/// std::nth_element at n/2 gives it); NaN for an empty vector. Takes a copy to partition.
double median(std::vector<double> v);

/// The `p`-quantile of `v`, 0 ≤ p ≤ 1, as the element at rank floor(p·(n − 1) + 0.5) of the
/// sorted values (no interpolation: it is always one of the values); NaN when empty.
double percentile(std::vector<double> v, double p);

/// The median absolute deviation from the median (unscaled); NaN when empty. Times 1.4826 it
/// estimates the standard deviation of normal data robustly.
double median_abs_deviation(const std::vector<double>& v);

/// 1.4826: the MAD of normal data times this is its standard deviation.
inline constexpr double kMadToSigma = 1.4826;

}  // namespace plumb
