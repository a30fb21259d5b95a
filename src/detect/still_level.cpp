#include "plumb/detect/still_level.hpp"

#include <algorithm>

#include "plumb/core/stats.hpp"

namespace plumb::detect {

double still_level(std::vector<double> window_variances, double floor) {
  if (window_variances.empty()) return floor;
  return std::max(median(std::move(window_variances)), floor);
}

bool within_still_level(double window_variance, double level, double factor, double floor) {
  // "Not above" rather than "at most": a window over a NaN reading is not taken for motion.
  return !(window_variance > factor * std::max(level, floor));
}

}  // namespace plumb::detect
