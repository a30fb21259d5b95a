#include "plumb/detect/static_detector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::detect {

bool StaticDetectorOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(window_s > 0)) return bad("window_s must be positive");
  if (!(min_pose_s > 0)) return bad("min_pose_s must be positive");
  if (!(trim_s >= 0)) return bad("trim_s must not be negative");
  if (!(max_gap_s > 0)) return bad("max_gap_s must be positive");
  if (!(min_still_start_s >= min_pose_s)) return bad("min_still_start_s must be >= min_pose_s");
  return true;
}

std::vector<double> windowed_variance_norm(const std::vector<Eigen::Vector3d>& x,
                                           std::size_t window) {
  const std::size_t n = x.size();
  std::vector<double> out(n, 0.0);
  if (n == 0) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : x) mean += v;
  mean /= static_cast<double>(n);
  // Prefix sums of the centred values and their squares.
  std::vector<std::array<long double, 6>> cum(n + 1);
  cum[0].fill(0.0L);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const long double d = x[i][k] - mean[k];
      cum[i + 1][k] = cum[i][k] + d;
      cum[i + 1][3 + k] = cum[i][3 + k] + d * d;
    }
  }
  const std::size_t half = window / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= half ? i - half : 0;
    const std::size_t b = std::min(n, i + half + 1);
    const long double m = static_cast<long double>(b - a);
    long double norm2 = 0.0L;
    for (int k = 0; k < 3; ++k) {
      const long double s = cum[b][k] - cum[a][k];
      const long double ss = cum[b][3 + k] - cum[a][3 + k];
      const long double var = std::max(0.0L, (ss - s * s / m) / std::max(1.0L, m - 1));
      norm2 += var * var;
    }
    out[i] = static_cast<double>(std::sqrt(norm2));
  }
  return out;
}

StaticDetector::StaticDetector(const io::ImuLog& log, StaticDetectorOptions options)
    : log_(log), options_(options) {
  require_valid(options_, "still detection options");
  PLUMB_ENSURE(log.has_accel() || log.has_gyro(), "static detection needs accel or gyro");
  for (std::size_t i = 1; i < log.t_s.size(); ++i) {
    const double step = log.t_s[i] - log.t_s[i - 1];
    if (GapRule{0.0, options_.max_gap_s}.is_gap(step, 0.0))
      throw DataError(fmt::format(
          "{}: the timestamps jump by {:.1f} s after t = {:.2f} s (sample {}); still poses need "
          "one continuous recording: cut the log at the gap",
          log.source, step, log.t_s[i - 1] - log.t_s.front(), i));
  }
  window_ = std::max<std::size_t>(
      3, static_cast<std::size_t>(std::lround(options_.window_s * log.rate_hz)));
  if (log.has_accel()) acc_var_ = windowed_variance_norm(log.accel_raw, window_);
  if (log.has_gyro() && (options_.use_gyro || !log.has_accel()))
    gyr_var_ = windowed_variance_norm(log.gyro_raw, window_);
}

std::vector<SampleRange> StaticDetector::runs(const std::vector<bool>& mask,
                                              std::size_t min_len) const {
  std::vector<SampleRange> out;
  const std::size_t n = mask.size();
  const auto trim = static_cast<std::size_t>(std::lround(options_.trim_s * log_.rate_hz));
  std::size_t i = 0;
  while (i < n) {
    while (i < n && !mask[i]) ++i;
    std::size_t j = i;
    while (j < n && mask[j]) ++j;
    if (j > i && j - i > 2 * trim) {
      SampleRange r{i + trim, j - trim};
      if (r.size() >= min_len) out.push_back(r);
    }
    i = j;
  }
  return out;
}

namespace {

double median_over(const std::vector<double>& v, SampleRange r) {
  if (r.size() == 0) return 0.0;
  return median(std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(r.begin),
                                    v.begin() + static_cast<std::ptrdiff_t>(r.end)));
}

}  // namespace

StillStart StaticDetector::still_start() const {
  // A first look at what "still" means in this log: the quietest tenth of the windows sets a
  // floor, and anything within 10× of it is still enough to find the still start.
  // A noiseless log (simulation) has a floor of rounding error; 1e-10 of the busy level
  // keeps that from being read as motion.
  auto floor_of = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::max(percentile(v, 0.1), 1e-10 * percentile(v, 0.9));
  };
  const double floor_a = floor_of(acc_var_);
  const double floor_g = floor_of(gyr_var_);
  const std::size_t n = log_.size();
  std::vector<bool> mask(n, true);
  for (std::size_t i = 0; i < n; ++i) {
    if (!acc_var_.empty() && acc_var_[i] > 10.0 * floor_a + 1e-300) mask[i] = false;
    if (!gyr_var_.empty() && gyr_var_[i] > 10.0 * floor_g + 1e-300) mask[i] = false;
  }
  const auto min_len =
      static_cast<std::size_t>(std::ceil(options_.min_still_start_s * log_.rate_hz));
  const auto found = runs(mask, min_len);
  if (found.empty()) {
    const auto longest = runs(mask, 1);
    double best = 0;
    for (const auto& r : longest)
      best = std::max(best, static_cast<double>(r.size()) / log_.rate_hz);
    throw DataError(fmt::format(
        "{}: no still start: the longest still stretch is {:.1f} s, shorter than the {:.1f} s "
        "needed; start the recording with the sensor at rest for 10-50 s",
        log_.source, best, options_.min_still_start_s));
  }
  StillStart s;
  s.range = found.front();
  if (!acc_var_.empty()) s.accel_variance = std::max(median_over(acc_var_, s.range), floor_a);
  if (!gyr_var_.empty()) s.gyro_variance = std::max(median_over(gyr_var_, s.range), floor_g);
  return s;
}

std::vector<SampleRange> StaticDetector::intervals(const StillStart& start, double factor) const {
  const std::size_t n = log_.size();
  std::vector<bool> mask(n, true);
  // A tiny floor keeps perfectly quantised (zero-variance) still starts usable.
  const double ta = factor * std::max(start.accel_variance, 1e-12);
  const double tg = factor * std::max(start.gyro_variance, 1e-12);
  for (std::size_t i = 0; i < n; ++i) {
    if (!acc_var_.empty() && acc_var_[i] > ta) mask[i] = false;
    if (!gyr_var_.empty() && gyr_var_[i] > tg) mask[i] = false;
  }
  const auto min_len = static_cast<std::size_t>(std::ceil(options_.min_pose_s * log_.rate_hz));
  return runs(mask, min_len);
}

}  // namespace plumb::detect
