#include "plumb/detect/turn_cut.hpp"

#include <algorithm>
#include <cmath>

namespace plumb::detect {
namespace {

// Prefix sums of x over `range`, in long double about the range's first sample: raw counts
// near 32768 lose nothing to the differences taken of them.
std::vector<Eigen::Matrix<long double, 3, 1>> prefix_sums(const std::vector<Eigen::Vector3d>& x,
                                                          SampleRange r) {
  std::vector<Eigen::Matrix<long double, 3, 1>> s(r.size() + 1);
  s[0].setZero();
  const Eigen::Vector3d origin = x[r.begin];
  for (std::size_t i = r.begin; i < r.end; ++i)
    s[i - r.begin + 1] = s[i - r.begin] + (x[i] - origin).cast<long double>();
  return s;
}

// Maximal runs of false in `turning`, offset by `base`, at least `min_len` long.
std::vector<SampleRange> still_runs(const std::vector<bool>& turning, std::size_t base,
                                    std::size_t min_len) {
  std::vector<SampleRange> out;
  std::size_t i = 0;
  while (i < turning.size()) {
    while (i < turning.size() && turning[i]) ++i;
    std::size_t j = i;
    while (j < turning.size() && !turning[j]) ++j;
    if (j - i >= min_len && j > i) out.push_back({base + i, base + j});
    i = j;
  }
  return out;
}

// Sums of x − origin and of |x − origin|² over a range, from prefix sums.
struct SpreadSums {
  std::vector<Eigen::Matrix<long double, 3, 1>> s;
  std::vector<long double> s2;
  // Trace of the sample covariance of [b, e) (offsets into the range).
  [[nodiscard]] long double trace(std::size_t b, std::size_t e) const {
    const auto n = static_cast<long double>(e - b);
    const auto sum = s[e] - s[b];
    return (s2[e] - s2[b] - sum.squaredNorm() / n) / (n - 1);
  }
};

SpreadSums spread_sums(const std::vector<Eigen::Vector3d>& x, SampleRange r) {
  SpreadSums out{prefix_sums(x, r), std::vector<long double>(r.size() + 1, 0.0L)};
  const Eigen::Vector3d origin = x[r.begin];
  for (std::size_t i = r.begin; i < r.end; ++i)
    out.s2[i - r.begin + 1] =
        out.s2[i - r.begin] + (x[i] - origin).cast<long double>().squaredNorm();
  return out;
}

}  // namespace

std::optional<SampleRange> still_core(const std::vector<Eigen::Vector3d>& x, SampleRange range,
                                      double max_spread, std::size_t min_len, std::size_t step) {
  const std::size_t floor = std::max<std::size_t>(min_len, 2);
  if (range.size() < floor) return std::nullopt;
  step = std::max<std::size_t>(step, 1);
  const SpreadSums sums = spread_sums(x, range);
  std::size_t b = 0, e = range.size();
  while (sums.trace(b, e) > max_spread) {
    if (e - b < floor + step) return std::nullopt;
    if (sums.trace(b + step, e) <= sums.trace(b, e - step))
      b += step;
    else
      e -= step;
  }
  return SampleRange{range.begin + b, range.begin + e};
}

std::vector<SampleRange> cut_at_turns(const std::vector<Eigen::Vector3d>& x, SampleRange range,
                                      double still_variance_norm, const TurnCutOptions& options,
                                      std::vector<SampleRange>* turns) {
  const std::size_t w = std::max<std::size_t>(options.window, 2);
  if (range.size() < 2 * w || !(still_variance_norm > 0)) return {range};
  const auto s = prefix_sums(x, range);
  // The step between the means of [i − w, i) and [i, i + w) has expected squared length
  // 2·Σσ²/w under white noise; Σσ² ≤ √3 × the variance norm (equal when the axes agree).
  const long double expected = 2.0L * std::sqrt(3.0L) * still_variance_norm / w;
  const long double limit = options.step_factor / 3.0L * expected;
  std::vector<bool> turning(range.size(), false);
  bool any = false;
  for (std::size_t i = w; i + w <= range.size(); ++i) {
    const auto step = ((s[i + w] - s[i]) - (s[i] - s[i - w])) / static_cast<long double>(w);
    if (step.squaredNorm() <= limit) continue;
    // The turn lies somewhere in the two windows.
    std::fill(turning.begin() + static_cast<std::ptrdiff_t>(i - w),
              turning.begin() + static_cast<std::ptrdiff_t>(i + w), true);
    any = true;
  }
  if (!any) return {range};
  if (turns != nullptr) {
    std::vector<bool> still(turning.size());
    std::transform(turning.begin(), turning.end(), still.begin(), [](bool t) { return !t; });
    for (const auto& t : still_runs(still, range.begin, 1)) turns->push_back(t);
  }
  return still_runs(turning, range.begin, options.min_len);
}

}  // namespace plumb::detect
