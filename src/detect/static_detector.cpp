#include "plumb/detect/static_detector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <future>

#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/detect/still_level.hpp"
#include "plumb/detect/turn_cut.hpp"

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
  if (!(short_window_s > 0)) return bad("short_window_s must be positive");
  if (!(short_min_pose_s > 0)) return bad("short_min_pose_s must be positive");
  if (!(rate_tolerance > 0)) return bad("rate_tolerance must be positive");
  if (!(turn_window_s > 0)) return bad("turn_window_s must be positive");
  if (!(turn_step_factor > 0)) return bad("turn_step_factor must be positive");
  return true;
}

namespace {

// A sum kept to twice double precision (TwoSum: each addition's rounding error is carried in
// `lo`), so that a window's sums can be slid along the log, adding the sample that enters and
// subtracting the one that leaves, without drifting from the window's exact sums.
struct ExactSum {
  double hi = 0.0, lo = 0.0;
  void add(double x) {
    const double s = hi + x, back = s - hi;
    lo += (hi - (s - back)) + (x - back);
    hi = s;
  }
  [[nodiscard]] long double value() const {
    return static_cast<long double>(hi) + static_cast<long double>(lo);
  }
};

// The centred values' sum and sum of squares over a sliding window, per axis.
struct WindowSums {
  ExactSum s[3], ss[3];
  void add(const Eigen::Vector3d& d, double sign) {
    for (int k = 0; k < 3; ++k) {
      s[k].add(sign * d[k]);
      ss[k].add(sign * d[k] * d[k]);
    }
  }
};

}  // namespace

std::vector<double> windowed_variance_norm(const std::vector<Eigen::Vector3d>& x,
                                           std::size_t window) {
  const std::size_t n = x.size();
  std::vector<double> out(n, 0.0);
  if (n == 0) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : x) mean += v;
  mean /= static_cast<double>(n);
  // The window [a, b) about sample i, slid along (values centred on the log's mean).
  const std::size_t half = window / 2;
  WindowSums sums;
  std::size_t a = 0, b = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const std::size_t bi = std::min(n, i + half + 1); b < bi; ++b) sums.add(x[b] - mean, 1);
    for (const std::size_t ai = i >= half ? i - half : 0; a < ai; ++a) sums.add(x[a] - mean, -1);
    // ss − s²/m cancels nearly all its digits on a pose far from the log's mean: in long double.
    const auto m = static_cast<long double>(b - a);
    double norm2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const long double s = sums.s[k].value(), ss = sums.ss[k].value();
      const auto var =
          static_cast<double>(std::max(0.0L, (ss - s * s / m) / std::max(1.0L, m - 1)));
      norm2 += var * var;
    }
    out[i] = std::sqrt(norm2);
  }
  return out;
}

std::vector<Eigen::Vector3d> windowed_mean(const std::vector<Eigen::Vector3d>& x,
                                           std::size_t window) {
  const std::size_t n = x.size();
  std::vector<Eigen::Vector3d> out(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> cum(n + 1, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) cum[i + 1] = cum[i] + x[i];
  const std::size_t half = window / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= half ? i - half : 0;
    const std::size_t b = std::min(n, i + half + 1);
    out[i] = (cum[b] - cum[a]) / static_cast<double>(b - a);
  }
  return out;
}

Stillness stillness(const std::vector<Eigen::Vector3d>& x, SampleRange r) {
  Stillness s;
  if (r.size() < 3) return s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double mean_norm = 0.0;
  for (std::size_t i = r.begin; i < r.end; ++i) {
    mean += x[i];
    mean_norm += x[i].norm();
  }
  const auto n = static_cast<double>(r.size());
  mean /= n;
  mean_norm /= n;
  double var = 0.0, mssd = 0.0;
  for (std::size_t i = r.begin; i < r.end; ++i) {
    var += (x[i] - mean).squaredNorm();
    if (i + 1 < r.end) mssd += (x[i + 1] - x[i]).squaredNorm();
  }
  var /= n - 1;
  mssd /= n - 1;
  s.shortfall = mean_norm > 0 ? 1.0 - mean.norm() / mean_norm : 0.0;
  // A quantised still sensor can read the same code for a whole pose: no spread, still.
  s.smoothness = mssd > 0 ? var / (0.5 * mssd) : (var > 0 ? 1e9 : 1.0);
  return s;
}

StaticDetector::StaticDetector(const io::ImuLog& log, StaticDetectorOptions options)
    : log_(log), options_(options) {
  require_valid(options_, "still detection options");
  PLUMB_ENSURE(log.has_accel() || log.has_gyro(), "static detection needs accel or gyro");
  for (std::size_t i = 1; i < log.t_s.size(); ++i) {
    const double step = log.t_s[i] - log.t_s[i - 1];
    if (GapRule{0.0, options_.max_gap_s}.is_gap(step, 0.0))
      throw DataError(fmt::format("{}: the timestamps jump by {:.1f} s after t = {:.2f} s (sample "
                                  "{}); still poses need "
                                  "one continuous recording: cut the log at the gap",
                                  log.source, step, log.t_s[i - 1] - log.t_s.front(), i),
                      Remedy::kSplitAtGaps);
  }
  compute_variances(options_.window_s);
  std::string no_start;
  start_ = find_still_start(&no_start);
  if (!start_) start_ = find_quietest_windows(&failure_);
  if (start_ && start_->rule == StillRule::kQuietestWindows)
    start_->description = no_start + "; " + start_->description;
}

namespace {

// The quietest tenth of the windows' level. A noiseless log (simulation) has a floor of
// rounding error; 1e-10 of the busy level keeps that from being read as motion.
double floor_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::max(percentile(v, 0.1), 1e-10 * percentile(v, 0.9));
}

}  // namespace

void StaticDetector::compute_variances(double window_s) {
  window_ =
      std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(window_s * log_.rate_hz)));
  // The two sensors' variances and floors are independent: the gyroscope's on a second thread
  // when the log is long enough to pay for handing it over (a live recording's detector runs
  // often, on a few seconds).
  const bool gyro = log_.has_gyro() && (options_.use_gyro || !log_.has_accel());
  auto gyro_part = [this] {
    gyr_var_ = windowed_variance_norm(log_.gyro_raw, window_);
    gyr_floor_ = floor_of(gyr_var_);
  };
  std::future<void> gyr = gyro && log_.size() >= (1u << 14)
                              ? std::async(std::launch::async, gyro_part)
                              : std::future<void>();
  if (log_.has_accel()) acc_var_ = windowed_variance_norm(log_.accel_raw, window_);
  acc_floor_ = floor_of(acc_var_);
  if (gyr.valid())
    gyr.get();
  else if (gyro)
    gyro_part();
  else {
    gyr_var_.clear();
    gyr_floor_ = 0.0;
  }
}

// Runs of still samples, each widened by `dilate` samples a side (a still window's centre
// stands for all its samples), trimmed, and kept when at least `min_len` long.
std::vector<SampleRange> StaticDetector::runs(const std::vector<bool>& mask, std::size_t min_len,
                                              std::size_t dilate) const {
  std::vector<SampleRange> out;
  const std::size_t n = mask.size();
  const auto trim = static_cast<std::size_t>(std::lround(options_.trim_s * log_.rate_hz));
  std::size_t i = 0;
  while (i < n) {
    while (i < n && !mask[i]) ++i;
    std::size_t j = i;
    while (j < n && mask[j]) ++j;
    const std::size_t lo = i >= dilate ? i - dilate : 0;
    const std::size_t hi = std::min(n, j + dilate);
    if (j > i && hi - lo > 2 * trim) {
      SampleRange r{lo + trim, hi - trim};
      if (r.size() >= min_len) out.push_back(r);
    }
    i = j;
  }
  return out;
}

namespace {

std::vector<double> slice(const std::vector<double>& v, SampleRange r) {
  return {v.begin() + static_cast<std::ptrdiff_t>(r.begin),
          v.begin() + static_cast<std::ptrdiff_t>(r.end)};
}

}  // namespace

// A first look at what "still" means in this log: the quietest tenth of the windows sets a
// floor, and the first stretch within 10x of it and min_still_start_s long is the still start.
std::optional<StillStart> StaticDetector::find_still_start(std::string* failure) const {
  const double floor_a = acc_floor_;
  const double floor_g = gyr_floor_;
  const std::size_t n = log_.size();
  std::vector<bool> mask(n, true);
  for (std::size_t i = 0; i < n; ++i) {
    if (!acc_var_.empty() && acc_var_[i] > 10.0 * floor_a + 1e-300) mask[i] = false;
    if (!gyr_var_.empty() && gyr_var_[i] > 10.0 * floor_g + 1e-300) mask[i] = false;
  }
  const auto min_len =
      static_cast<std::size_t>(std::ceil(options_.min_still_start_s * log_.rate_hz));
  // Holds joined by slow turns can be as quiet as a still start: cut where it turns beyond
  // the quietest windows' own noise (a still start is held truly still).
  const auto found = cut_turns(runs(mask, min_len), floor_a, floor_g, min_len, nullptr);
  if (found.empty()) {
    double best = 0;
    for (const auto& r : runs(mask, 1))
      best = std::max(best, static_cast<double>(r.size()) / log_.rate_hz);
    *failure = fmt::format("no still start of {:g} s (the longest still stretch is {:.1f} s)",
                           options_.min_still_start_s, best);
    return std::nullopt;
  }
  // A slow turn can be as quiet as a still start; its mean is short of its samples.
  const auto still = first_not_moving(found);
  if (!still) {
    const Stillness m = stillness(log_.accel_raw, found.front());
    *failure = fmt::format(
        "no still start: the {} quiet stretch(es) of {:g} s or more are moving (the first, at "
        "{:.1f} s, reads a mean {:.1f} % shorter than its samples)",
        found.size(), options_.min_still_start_s, log_.t_s[found.front().begin] - log_.t_s.front(),
        100.0 * m.shortfall);
    return std::nullopt;
  }
  StillStart s;
  s.range = *still;
  s.window_s = options_.window_s;
  if (!acc_var_.empty()) s.accel_variance = still_level(slice(acc_var_, s.range), floor_a);
  if (!gyr_var_.empty()) s.gyro_variance = still_level(slice(gyr_var_, s.range), floor_g);
  s.description = fmt::format("still level from the still start ({:.1f} s, {:g} s window)",
                              static_cast<double>(s.range.size()) / log_.rate_hz, s.window_s);
  return s;
}

// No still start: the still level is the quietest tenth of the short windows, and a still
// gyroscope must read near the quiet windows' median rate (its bias), so a slow steady turn,
// quiet in variance, is not taken for still.
std::optional<StillStart> StaticDetector::find_quietest_windows(std::string* failure) {
  compute_variances(std::min(options_.short_window_s, options_.window_s));
  StillStart s;
  s.rule = StillRule::kQuietestWindows;
  s.window_s = static_cast<double>(window_) / log_.rate_hz;
  s.accel_variance = acc_floor_;
  s.gyro_variance = gyr_floor_;
  if (!gyr_var_.empty()) {
    const auto rate = windowed_mean(log_.gyro_raw, window_);
    std::vector<double> quiet[3];
    for (std::size_t i = 0; i < rate.size(); ++i)
      if (gyr_var_[i] <= s.gyro_variance &&
          (acc_var_.empty() || acc_var_[i] <= 10 * s.accel_variance))
        for (int k = 0; k < 3; ++k) quiet[k].push_back(rate[i][k]);
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) bias[k] = quiet[k].empty() ? 0.0 : median(quiet[k]);
    rate_offset_.resize(rate.size());
    for (std::size_t i = 0; i < rate.size(); ++i) rate_offset_[i] = (rate[i] - bias).norm();
    rate_limit_ = options_.rate_tolerance * std::sqrt(std::max(s.gyro_variance, 1e-12));
  }
  const auto found = intervals(s, 1.0 * 10.0);
  if (found.empty()) {
    *failure = fmt::format(
        "no still interval: no stretch of {:g} s is within 10x of the log's quietest windows",
        options_.short_min_pose_s);
    return std::nullopt;
  }
  const auto still = first_not_moving(found);
  if (!still) {
    *failure = fmt::format(
        "no still interval: the log's {} quietest stretches are all moving (a slow tumble)",
        found.size());
    return std::nullopt;
  }
  s.range = *still;
  s.description =
      fmt::format("still level from the quietest tenth of the {:g} s windows", s.window_s);
  return s;
}

std::optional<SampleRange> StaticDetector::first_not_moving(
    const std::vector<SampleRange>& ranges) const {
  for (const auto& r : ranges)
    if (acc_var_.empty() || !stillness(log_.accel_raw, r).moving()) return r;
  return std::nullopt;
}

bool StaticDetector::turning(std::size_t i) const {
  return !rate_offset_.empty() && rate_offset_[i] > rate_limit_;
}

StillStart StaticDetector::still_start() const {
  if (!start_)
    throw DataError(fmt::format(
        "{}: {}; start the recording with the sensor at rest for 10-50 s, or hold each pose "
        "still for 1-2 s",
        log_.source, failure_));
  return *start_;
}

// Each range cut where the accelerometer, then the gyroscope, turns (against the variance
// norms taken as still [in²]: a threshold that takes a wider spread for still takes larger
// steps too); the parts of min_len samples or more.
std::vector<SampleRange> StaticDetector::cut_turns(std::vector<SampleRange> ranges,
                                                   double accel_level, double gyro_level,
                                                   std::size_t min_len,
                                                   std::vector<SampleRange>* turns) const {
  if (!options_.cut_at_turns) return ranges;
  TurnCutOptions o;
  o.window = std::max<std::size_t>(
      2, static_cast<std::size_t>(std::lround(options_.turn_window_s * log_.rate_hz)));
  o.step_factor = options_.turn_step_factor;
  o.min_len = min_len;
  auto cut_by = [&](const std::vector<Eigen::Vector3d>& x, double level) {
    if (x.empty() || !(level > 0)) return;
    std::vector<SampleRange> parts;
    for (const auto& r : ranges)
      for (const auto& p : cut_at_turns(x, r, level, o, turns)) parts.push_back(p);
    ranges = std::move(parts);
  };
  cut_by(log_.accel_raw, accel_level);
  if (options_.use_gyro) cut_by(log_.gyro_raw, gyro_level);
  return ranges;
}

std::vector<SampleRange> StaticDetector::intervals(const StillStart& start, double factor,
                                                   std::vector<SampleRange>* turns) const {
  const std::size_t n = log_.size();
  std::vector<bool> mask(n, true);
  // A tiny floor keeps perfectly quantised (zero-variance) still starts usable.
  constexpr double kFloor = 1e-12;
  for (std::size_t i = 0; i < n; ++i) {
    if (!acc_var_.empty() && !within_still_level(acc_var_[i], start.accel_variance, factor, kFloor))
      mask[i] = false;
    if (!gyr_var_.empty() && !within_still_level(gyr_var_[i], start.gyro_variance, factor, kFloor))
      mask[i] = false;
    if (turning(i)) mask[i] = false;
  }
  if (start.rule == StillRule::kQuietestWindows) {
    const auto min_len =
        static_cast<std::size_t>(std::ceil(options_.short_min_pose_s * log_.rate_hz));
    return cut_turns(runs(mask, min_len, window_ / 2), factor * start.accel_variance,
                     factor * start.gyro_variance, min_len, turns);
  }
  const auto min_len = static_cast<std::size_t>(std::ceil(options_.min_pose_s * log_.rate_hz));
  const auto min_part =
      static_cast<std::size_t>(std::ceil(options_.short_min_pose_s * log_.rate_hz));
  return cut_turns(runs(mask, min_len), factor * start.accel_variance, factor * start.gyro_variance,
                   min_part, turns);
}

}  // namespace plumb::detect
