#include "plumb/noise/noise_analysis.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>

#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"

namespace plumb::noise {
namespace {

// Rows read before the units are decided (from their mean |a| and whether they are integers).
constexpr std::size_t kUnitProbeRows = 256;
// Samples held back while a long step may still turn out to be a gap (a break must reach the
// Allan accumulator before the samples after it): a step is judged when the clock has had
// time to catch up, or earlier when this many samples wait (1.5 MB at 6 channels), which
// takes a delivery burst longer than that for a gap.
constexpr std::size_t kMaxHeldRows = 1 << 15;

template <typename Units, typename Parse>
std::optional<Units> unit_hint(const io::Layout& layout, io::Role first, Parse parse) {
  for (int k = 0; k < 3; ++k) {
    const std::string& h = layout.unit_hints[static_cast<int>(first) + k];
    if (h.empty()) continue;
    if (auto u = parse(h)) return u;
  }
  return std::nullopt;
}

// How one sensor's readings become SI: a full model, or a factor.
struct ToSi {
  std::optional<Eigen::Matrix3d> matrix;  // SI = matrix · (raw − bias)
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  double factor = 1.0;  // SI = factor · raw, when no matrix
  Eigen::Vector3d apply(const Eigen::Vector3d& raw) const {
    return matrix ? Eigen::Vector3d(*matrix * (raw - bias)) : Eigen::Vector3d(factor * raw);
  }
};

double accel_si(AccelUnits u) { return u == AccelUnits::kG ? kStandardGravity : 1.0; }
double gyro_si(GyroUnits u) { return u == GyroUnits::kDegPerSecond ? 1.0 / kDegPerRad : 1.0; }

ToSi decide_accel(const NoiseAnalysisOptions& o, const io::Layout& layout,
                  const std::vector<Eigen::Vector3d>& probe, const std::string& path,
                  std::vector<std::string>& decisions) {
  ToSi t;
  if (o.calibration && o.calibration->accelerometer) {
    const auto& m = o.calibration->accelerometer->model;
    t.matrix = m.matrix() * accel_si(m.output_units);
    t.bias = m.bias;
    decisions.push_back(fmt::format("accelerometer: calibration model, {} -> {} (then m/s^2)",
                                    to_string(m.input_units), to_string(m.output_units)));
    return t;
  }
  if (o.accel_counts_per_g > 0) {
    t.factor = kStandardGravity / o.accel_counts_per_g;
    decisions.push_back(fmt::format("accelerometer: counts / {:g} per g", o.accel_counts_per_g));
    return t;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : probe) mean += v;
  mean /= static_cast<double>(std::max<std::size_t>(probe.size(), 1));
  std::optional<AccelUnits> u = o.read.accel_units;
  std::string how = "given";
  if (!u) {
    u = unit_hint<AccelUnits>(layout, io::Role::kAx, parse_accel_units);
    how = "from the column names";
  }
  if (!u) {
    const double norm = mean.norm();
    u = norm > 0.5 && norm < 2.0    ? AccelUnits::kG
        : norm > 5.0 && norm < 20.0 ? AccelUnits::kMetersPerSecond2
                                    : AccelUnits::kCounts;
    how = fmt::format("from the still |a| = {:.6g}", norm);
  }
  if (*u == AccelUnits::kCounts)
    throw InputError(
        fmt::format("{}: the accelerometer reads raw counts (|a| = {:.6g})", path, mean.norm()),
        Remedy::kGiveAccelScale);
  t.factor = accel_si(*u);
  decisions.push_back(fmt::format("accelerometer units: {} ({})", to_string(*u), how));
  return t;
}

ToSi decide_gyro(const NoiseAnalysisOptions& o, const io::Layout& layout,
                 const std::vector<Eigen::Vector3d>& probe, const std::string& path,
                 std::vector<std::string>& decisions) {
  ToSi t;
  if (o.calibration && o.calibration->gyroscope) {
    const auto& m = o.calibration->gyroscope->model;
    t.matrix = m.matrix * gyro_si(m.output_units);
    t.bias = m.bias;
    decisions.push_back(fmt::format("gyroscope: calibration model, {} -> {} (then rad/s)",
                                    to_string(m.input_units), to_string(m.output_units)));
    return t;
  }
  if (o.gyro_counts_per_dps > 0) {
    t.factor = 1.0 / (kDegPerRad * o.gyro_counts_per_dps);
    decisions.push_back(fmt::format("gyroscope: counts / {:g} per deg/s", o.gyro_counts_per_dps));
    return t;
  }
  std::optional<GyroUnits> u = o.read.gyro_units;
  std::string how = "given";
  if (!u) {
    u = unit_hint<GyroUnits>(layout, io::Role::kGx, parse_gyro_units);
    how = "from the column names";
  }
  const bool integers =
      !probe.empty() && std::all_of(probe.begin(), probe.end(), [](const auto& v) {
        return (v.array() == v.array().round()).all();
      });
  if (!u && integers) u = GyroUnits::kCounts;
  if (!u)
    throw InputError(fmt::format("{}: cannot tell the gyroscope units from the data", path),
                     Remedy::kGiveGyroUnits);
  if (*u == GyroUnits::kCounts)
    throw InputError(fmt::format("{}: the gyroscope reads raw counts{}", path,
                                 integers && !o.read.gyro_units ? " (integer readings)" : ""),
                     Remedy::kGiveGyroScale);
  t.factor = gyro_si(*u);
  decisions.push_back(fmt::format("gyroscope units: {} ({})", to_string(*u), how));
  return t;
}

}  // namespace

double adev_at(const noise::AllanCurve& curve, double tau_s) {
  const auto& p = curve.points;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if (p[i].tau_s <= tau_s && tau_s <= p[i + 1].tau_s) {
      const double f = std::log(tau_s / p[i].tau_s) / std::log(p[i + 1].tau_s / p[i].tau_s);
      return std::exp(std::log(p[i].adev) + f * std::log(p[i + 1].adev / p[i].adev));
    }
  }
  if (p.size() == 1 && p[0].tau_s == tau_s) return p[0].adev;
  return 0.0;
}

namespace {

std::vector<AxisNoise> axes_of(std::vector<noise::AllanCurve> curves,
                               const std::vector<std::string>& names,
                               const std::vector<bool>& is_gyro, const NoiseFitOptions& fit) {
  PLUMB_ENSURE(names.size() == curves.size() && is_gyro.size() == names.size(),
               "one name and kind per channel");
  std::vector<AxisNoise> out;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    AxisNoise a;
    a.name = names[c];
    a.gyro = is_gyro[c];
    a.unit = a.gyro ? "rad/s" : "m/s^2";
    a.curve = std::move(curves[c]);
    a.fit = fit_noise(a.curve, fit);
    a.adev_1s = adev_at(a.curve, 1.0);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

std::vector<AxisNoise> analyze_channels(const noise::AllanAccumulator& acc, double rate_hz,
                                        const std::vector<std::string>& names,
                                        const std::vector<bool>& is_gyro,
                                        const noise::AllanOptions& allan,
                                        const NoiseFitOptions& fit) {
  return axes_of(acc.compute(rate_hz, allan), names, is_gyro, fit);
}

std::vector<AxisNoise> analyze_channels(const noise::StreamingAllan& acc, double rate_hz,
                                        const std::vector<std::string>& names,
                                        const std::vector<bool>& is_gyro,
                                        const noise::AllanOptions& allan,
                                        const NoiseFitOptions& fit) {
  return axes_of(acc.compute(rate_hz, allan), names, is_gyro, fit);
}

namespace {

// What the analysis reads, decided before the first row: the sensors, the clock, the channels.
struct Columns {
  bool has_a = false, has_g = false, has_t = false;
  double tscale = 1.0;         // timestamp units to seconds
  std::optional<double> rate;  // given or from the preamble; else the timestamps' at the end
  std::vector<std::string> names;
  std::vector<bool> is_gyro;
};

Columns columns_of(const io::RowSource& reader, const NoiseAnalysisOptions& o,
                   std::vector<std::string>& decisions) {
  const std::string& path = reader.path();
  const io::Layout& L = reader.layout();
  using io::Role;
  Columns c;
  c.has_a = L.has(Role::kAx) && L.has(Role::kAy) && L.has(Role::kAz);
  c.has_g = L.has(Role::kGx) && L.has(Role::kGy) && L.has(Role::kGz);
  if (!c.has_a && !c.has_g)
    throw InputError(
        fmt::format("{}: no accelerometer or gyroscope columns (all three axes) recognised in '{}'",
                    path, fmt::join(L.names, ",")),
        Remedy::kNameColumns);
  c.has_t = L.has(Role::kTime);
  c.tscale = c.has_t ? seconds_per(L.time_units.value_or(TimeUnits::kSeconds)) : 1.0;
  c.rate = o.read.rate_hz;
  if (!c.rate && !c.has_t) c.rate = L.preamble_rate_hz;
  if (!c.has_t && !c.rate)
    throw InputError(fmt::format("{}: no time column and no rate", path), Remedy::kGiveRate);
  if (c.rate && c.has_t)
    decisions.push_back(
        fmt::format("rate {:g} Hz as given (timestamps only checked for gaps)", *c.rate));
  else if (c.rate)
    decisions.push_back(fmt::format("no time column: rate {:g} Hz{}", *c.rate,
                                    o.read.rate_hz ? "" : " from the preamble"));

  if (c.has_a)
    for (const char* n : {"accel x", "accel y", "accel z"}) {
      c.names.emplace_back(n);
      c.is_gyro.push_back(false);
    }
  if (c.has_g)
    for (const char* n : {"gyro x", "gyro y", "gyro z"}) {
      c.names.emplace_back(n);
      c.is_gyro.push_back(true);
    }
  return c;
}

Eigen::Vector3d v3(const io::Row& row, io::Role first) {
  const int k = static_cast<int>(first);
  return Eigen::Vector3d(row.value[k], row.value[k + 1], row.value[k + 2]);
}

// One streamed pass over the rows: each row's timestamp checked for gaps, its readings held in
// a probe until the units are decided, then fed in SI units to the Allan accumulator.
class StillPass {
 public:
  StillPass(io::RowSource& reader, const NoiseAnalysisOptions& o, const Columns& cols,
            NoiseAnalysis& r)
      : reader_(reader),
        o_(o),
        cols_(cols),
        r_(r),
        path_(reader.path()),
        acc_(static_cast<int>(cols.names.size()), o.allan.points_per_decade),
        values_(cols.names.size()) {}

  // The read loop.
  void read_rows() {
    io::Row row;
    while (reader_.next(row)) {
      const std::size_t idx = rows_;
      if (cols_.has_t && !take_time(row, idx)) continue;
      prev_line_ = row.line;
      ++rows_;
      using io::Role;
      const Eigen::Vector3d a = cols_.has_a ? v3(row, Role::kAx) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d g = cols_.has_g ? v3(row, Role::kGx) : Eigen::Vector3d::Zero();
      if (!to_a_ && !to_g_) {
        if (cols_.has_a) probe_a_.push_back(a);
        if (cols_.has_g) probe_g_.push_back(g);
        if (std::max(probe_a_.size(), probe_g_.size()) >= kUnitProbeRows) decide();
      } else {
        feed(a, g);
      }
      if (o_.progress && (rows_ & 0xffff) == 0)
        o_.progress(reader_.bytes_read(), reader_.total_bytes());
    }
  }

  // After the last row: the candidate gaps still pending judged at the end, a short log's
  // units decided from what it has, the last stretch's span added.
  void finish_rows() {
    for (const auto& c : candidates_) judge(c, prev_t_, rows_ - 1);
    candidates_.clear();
    if (!to_a_ && !to_g_) decide();
    release();
    if (o_.progress) o_.progress(reader_.total_bytes(), reader_.total_bytes());
    if (rows_ == 0) throw InputError(fmt::format("{}: no data rows", path_));
    if (reader_.skipped_rows() + dropped_ > 0)
      r_.warnings.push_back(fmt::format(
          "skipped {} malformed rows; first: {}", reader_.skipped_rows() + dropped_,
          reader_.skipped_rows() > 0 ? reader_.first_skip_message() : "timestamp not increasing"));
    if (cols_.has_t) {
      span_sum_ += prev_t_ - seg_t0_;
      steps_sum_ += rows_ - 1 - seg_begin_;
    }
  }

  // The rate, the counts, the gaps' warning and the curves into the result.
  void summarise() {
    std::optional<double> rate = cols_.rate;
    if (!rate) {
      if (!(span_sum_ > 0)) throw DataError(fmt::format("{}: the timestamps span no time", path_));
      rate = static_cast<double>(steps_sum_) / span_sum_;
      r_.decisions.push_back(fmt::format("rate {:.6g} Hz: the mean of the timestamps", *rate));
    }
    r_.samples = rows_;
    r_.rate_hz = *rate;
    r_.duration_s = cols_.has_t ? span_sum_ : static_cast<double>(rows_) / *rate;
    r_.segments = acc_.segments();
    if (!r_.gaps.empty()) {
      const auto worst = std::max_element(r_.gaps.begin(), r_.gaps.end(),
                                          [](auto& x, auto& y) { return x.length_s < y.length_s; });
      r_.warnings.push_back(fmt::format(
          "{} gaps in the timestamps, the longest {:.4g} s at {}:{}; the log was cut there into "
          "{} pieces, pooled",
          r_.gaps.size(), worst->length_s, path_, worst->line, r_.segments));
    }
    r_.memory_bytes = acc_.bytes() + kMaxHeldRows * sizeof(Sample);
    r_.axes = analyze_channels(acc_, *rate, cols_.names, cols_.is_gyro, o_.allan, o_.fit);
  }

 private:
  // A long step is only a candidate gap: host arrival times (USB, serial) pause and then
  // deliver the buffered samples in a burst, and the clock catches up. A gap is a step whose
  // delay persists: checked 2·step/mean_step + 50 rows later.
  struct Candidate {
    std::size_t idx;     // sample index of the row after the step
    std::uint64_t line;  // its line
    double t_before, t_after, step, mean_step, limit;
    std::size_t decide_at;  // sample index at which to judge
  };

  void feed(const Eigen::Vector3d& a, const Eigen::Vector3d& g) {
    std::size_t c = 0;
    Sample s{};  // written in place: a copy of the runtime-sized values_ cost a call a row
    if (cols_.has_a) {
      const Eigen::Vector3d v = to_a_->apply(a);
      for (int k = 0; k < 3; ++k) s[c++] = v[k];
    }
    if (cols_.has_g) {
      const Eigen::Vector3d v = to_g_->apply(g);
      for (int k = 0; k < 3; ++k) s[c++] = v[k];
    }
    held_.push_back(s);
    if (held_.size() > kMaxHeldRows && !candidates_.empty()) {
      const Candidate c = candidates_.front();
      candidates_.erase(candidates_.begin());
      judge(c, prev_t_, rows_ - 1);
    }
    release();
  }

  // The held samples no pending candidate gap can break, into the accumulator (a confirmed
  // break first where it falls).
  void release() {
    const std::size_t limit =
        candidates_.empty() ? std::numeric_limits<std::size_t>::max() : candidates_.front().idx;
    while (!held_.empty() && acc_.size() < limit) {
      if (!late_breaks_.empty() && late_breaks_.front() == acc_.size()) {
        acc_.break_segment();
        late_breaks_.erase(late_breaks_.begin());
      }
      const Sample& s = held_.front();
      if (o_.on_sample) o_.on_sample(acc_.size(), s.data(), values_.size());
      acc_.add(s.data());
      held_.pop_front();
    }
  }

  // The units from the probe, then the probe fed.
  void decide() {
    const io::Layout& L = reader_.layout();
    if (cols_.has_a) to_a_ = decide_accel(o_, L, probe_a_, path_, r_.decisions);
    if (cols_.has_g) to_g_ = decide_gyro(o_, L, probe_g_, path_, r_.decisions);
    for (std::size_t i = 0; i < std::max(probe_a_.size(), probe_g_.size()); ++i)
      feed(cols_.has_a ? probe_a_[i] : Eigen::Vector3d::Zero(),
           cols_.has_g ? probe_g_[i] : Eigen::Vector3d::Zero());
    probe_a_.clear();
    probe_g_.clear();
  }

  void judge(const Candidate& c, double t_now, std::size_t idx_now) {
    const double expected = static_cast<double>(idx_now - c.idx + 1) * c.mean_step;
    const double behind = (t_now - c.t_before) - expected;
    if (!(behind > 0.5 * c.step)) return;
    if (!o_.split_gaps)
      throw InputError(
          fmt::format(
              "{}:{}: gap of {:.4g} s in the timestamps after t = {:.3f} s (mean step {:.3g} s; "
              "the clock stays {:.3g} s behind: samples are missing); the Allan deviation needs "
              "evenly sampled data",
              path_, c.line, c.step, c.t_before, c.mean_step, behind),
          Remedy::kSplitAtGaps);
    r_.gaps.push_back({c.line, c.t_before, c.step});
    span_sum_ += c.t_before - seg_t0_;
    steps_sum_ += c.idx - 1 - seg_begin_;
    seg_begin_ = c.idx;
    seg_t0_ = c.t_after;
    late_breaks_.push_back(c.idx);  // never released past a pending candidate: still ahead
  }

  // The row's timestamp: false when the row is dropped (not increasing, with skip_bad_rows).
  // A long step becomes a candidate gap; the candidates due by this row are judged.
  bool take_time(const io::Row& row, std::size_t idx) {
    const double t = row.value[static_cast<int>(io::Role::kTime)] * cols_.tscale;
    if (!(t > prev_t_)) {
      if (!o_.read.skip_bad_rows)
        throw InputError(fmt::format(
            "{}:{}: timestamp {:.9g} s is {} the previous row's ({}:{}); timestamps must "
            "increase",
            path_, row.line, t, t == prev_t_ ? "the same as" : "before", path_, prev_line_));
      ++dropped_;
      return false;
    }
    const std::size_t seg_rows = idx - seg_begin_;
    if (seg_rows == 0) seg_t0_ = t;
    if (seg_rows > 0) {
      const double step = t - prev_t_;
      // Mean step so far: this stretch's once it has a few rows, else the earlier ones'.
      double mean_step = 0;
      if (seg_rows >= 20)
        mean_step = (prev_t_ - seg_t0_) / static_cast<double>(seg_rows - 1);
      else if (steps_sum_ > 0)
        mean_step = span_sum_ / static_cast<double>(steps_sum_);
      const double limit =
          o_.max_gap_s > 0 ? o_.max_gap_s : (mean_step > 0 ? kAllanGap.limit_s(mean_step) : 1.0);
      if (step > limit) {
        const double ms = mean_step > 0 ? mean_step : step / 25.0;
        candidates_.push_back({idx, row.line, prev_t_, t, step, ms, limit,
                               idx + static_cast<std::size_t>(2.0 * step / ms) + 50});
      }
    }
    while (!candidates_.empty() && candidates_.front().decide_at <= idx) {
      const Candidate c = candidates_.front();
      candidates_.erase(candidates_.begin());
      judge(c, t, idx);
    }
    prev_t_ = t;
    release();
    return true;
  }

  io::RowSource& reader_;
  const NoiseAnalysisOptions& o_;
  const Columns& cols_;
  NoiseAnalysis& r_;
  const std::string& path_;
  // Accelerometer and gyroscope, at most 6 channels, in SI units.
  using Sample = std::array<double, 6>;
  noise::StreamingAllan acc_;
  std::deque<Sample> held_;  // fed, not yet released to acc_ (at most kMaxHeldRows + 1)

  std::vector<Eigen::Vector3d> probe_a_, probe_g_;
  std::optional<ToSi> to_a_, to_g_;
  std::vector<double> values_;
  std::vector<std::size_t> late_breaks_;  // confirmed breaks not yet reached by the accumulator

  double prev_t_ = -std::numeric_limits<double>::infinity(), seg_t0_ = 0;
  std::uint64_t prev_line_ = 0, rows_ = 0, dropped_ = 0;
  std::size_t seg_begin_ = 0;    // sample index where the current stretch starts
  double span_sum_ = 0;          // Σ over finished stretches of their time span [s]
  std::uint64_t steps_sum_ = 0;  // Σ over finished stretches of (rows − 1)
  std::vector<Candidate> candidates_;
};

NoiseAnalysis analyze_rows(io::RowSource& reader, const NoiseAnalysisOptions& o) {
  NoiseAnalysis r;
  r.source = reader.source();
  for (const auto& d : reader.layout().decisions) r.decisions.push_back(d);
  const Columns cols = columns_of(reader, o, r.decisions);
  StillPass pass(reader, o, cols, r);
  pass.read_rows();
  pass.finish_rows();
  pass.summarise();
  return r;
}

}  // namespace

bool NoiseAnalysisOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!read.IsValid(error) || !allan.IsValid(error) || !fit.IsValid(error)) return false;
  if (!(accel_counts_per_g >= 0) || !(gyro_counts_per_dps >= 0))
    return bad("a nominal scale of counts must be positive (0: none)");
  if (!(max_gap_s >= 0)) return bad("max_gap_s must not be negative (0: automatic)");
  return true;
}

NoiseAnalysis analyze_still_log(const std::string& path, const NoiseAnalysisOptions& options) {
  require_valid(options, "noise analysis options");
  const auto rows = io::open_rows(path, options.read);
  return analyze_rows(*rows, options);
}

NoiseAnalysis analyze_still_logs(const io::SplitPaths& paths, const NoiseAnalysisOptions& options) {
  require_valid(options, "noise analysis options");
  if (!paths.mag.empty())
    throw InputError(fmt::format(
        "{}: plumb noise characterises the accelerometer and the gyroscope; leave out the "
        "magnetometer file",
        paths.mag));
  if (paths.accel.empty() && paths.gyro.empty()) throw InputError("no log given");
  const auto rows = io::open_rows(paths, options.read);
  return analyze_rows(*rows, options);
}

NoiseAnalysis analyze_still_rows(io::RowSource& rows, const NoiseAnalysisOptions& options) {
  require_valid(options, "noise analysis options");
  return analyze_rows(rows, options);
}

models::MeasuredImuNoise NoiseAnalysis::imu_noise() const {
  models::MeasuredImuNoise k;
  k.update_rate_hz = rate_hz;
  models::TriadNoise acc{}, gyr{};
  int na = 0, ng = 0;
  for (const auto& a : axes) {
    models::AxisNoise x;
    x.noise_density = a.fit.fit.white > 0 ? a.fit.fit.white : a.fit.read_off.white;
    x.random_walk = a.fit.random_walk_reported;
    x.random_walk_is_bound = a.fit.random_walk_is_bound;
    x.bias_instability = a.fit.fit.bias_instability;
    if (a.gyro && ng < 3) gyr[ng++] = x;
    if (!a.gyro && na < 3) acc[na++] = x;
  }
  if (na == 3) k.accel = acc;
  if (ng == 3) k.gyro = gyr;
  return k;
}

}  // namespace plumb::noise
