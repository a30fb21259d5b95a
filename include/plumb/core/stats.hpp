#pragma once
/// @file
/// Small statistics shared by the calibrators.

#include <cmath>
#include <vector>

namespace plumb {

/// Root mean square of `v` (0 for an empty vector).
inline double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace plumb
