#include "plumb/core/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "plumb/core/gaps.hpp"

namespace plumb {

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

namespace {

// The k-th smallest of v (from 0), which may be reordered. Many integers spanning no more
// values than there are of them (raw counts, their differences and deviations) are counted,
// not partitioned: a pass to check and bound them, a pass to count, and the same value
// std::nth_element finds, in a third of its time.
double kth_smallest(std::vector<double>& v, std::size_t k) {
  const std::size_t n = v.size();
  if (n >= 4096) {
    double lo = v[0], hi = v[0];
    bool integers = true;
    for (const double x : v) {
      integers &= x == std::trunc(x);  // false for NaN and the infinities too
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (integers && hi - lo < static_cast<double>(n)) {
      std::vector<std::uint32_t> count(static_cast<std::size_t>(hi - lo) + 1, 0);
      for (const double x : v) ++count[static_cast<std::size_t>(x - lo)];
      std::size_t seen = 0;
      for (std::size_t j = 0;; ++j)
        if ((seen += count[j]) > k) return lo + static_cast<double>(j);
    }
  }
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return kth_smallest(v, v.size() / 2);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  p = std::clamp(p, 0.0, 1.0);
  const auto k = static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1) + 0.5));
  return kth_smallest(v, k);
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
