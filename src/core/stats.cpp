#include "plumb/core/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "plumb/core/gaps.hpp"

namespace plumb {

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  p = std::clamp(p, 0.0, 1.0);
  const auto k = static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1) + 0.5));
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

double median_abs_deviation(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double m = median(v);
  std::vector<double> dev(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) dev[i] = std::abs(v[i] - m);
  return median(std::move(dev));
}

double median_step_s(const std::vector<double>& t_s, std::size_t max_steps) {
  if (t_s.size() < 2) return 0.0;
  const std::size_t n = t_s.size() - 1;
  const std::size_t stride = max_steps > 0 ? std::max<std::size_t>(1, n / max_steps) : 1;
  std::vector<double> steps;
  steps.reserve(n / stride + 1);
  for (std::size_t i = 1; i < t_s.size(); i += stride) steps.push_back(t_s[i] - t_s[i - 1]);
  return median(std::move(steps));
}

}  // namespace plumb
