#include "plumb/noise/noise_analysis.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::noise {
namespace {

// Rows read before the units are decided (from their mean |a| and whether they are integers).
constexpr std::size_t kUnitProbeRows = 256;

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

std::vector<AxisNoise> analyze_channels(const noise::AllanAccumulator& acc, double rate_hz,
                                        const std::vector<std::string>& names,
                                        const std::vector<bool>& is_gyro,
                                        const noise::AllanOptions& allan,
                                        const NoiseFitOptions& fit) {
  PLUMB_ENSURE(
      names.size() == static_cast<std::size_t>(acc.channels()) && is_gyro.size() == names.size(),
      "one name and kind per channel");
  auto curves = acc.compute(rate_hz, allan);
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

namespace {

// The rows of one log, or of an accelerometer and a gyroscope file read in step (one file per
// sensor, as imu_tk writes them: the same samples, row by row, with the same timestamps).
class StillRows {
 public:
  StillRows(const std::string& path, const io::ReadOptions& o)
      : a_(std::make_unique<io::LogReader>(path, o)), layout_(a_->layout()), source_(path) {}

  StillRows(const io::SplitPaths& p, const io::ReadOptions& o) {
    if (!p.mag.empty())
      throw InputError(
          fmt::format("{}: plumb noise characterises the accelerometer and the "
                      "gyroscope; leave out the magnetometer file",
                      p.mag));
    if (p.accel.empty() && p.gyro.empty()) throw InputError("no log given");
    if (!p.accel.empty())
      a_ = std::make_unique<io::LogReader>(
          p.accel, io::sensor_file_options(p.accel, o, io::SensorFile::kAccel));
    if (!p.gyro.empty()) {
      auto g = std::make_unique<io::LogReader>(
          p.gyro, io::sensor_file_options(p.gyro, o, io::SensorFile::kGyro));
      if (a_)
        g_ = std::move(g);
      else
        a_ = std::move(g);
    }
    layout_ = a_->layout();
    source_ = a_->path();
    for (auto& d : layout_.decisions) d = a_->path() + ": " + d;
    if (!g_) return;
    source_ += " + " + g_->path();
    const io::Layout& gl = g_->layout();
    for (std::size_t i = 0; i < gl.roles.size(); ++i) {
      const io::Role r = gl.roles[i];
      if (r < io::Role::kGx || r > io::Role::kGz) continue;
      layout_.names.push_back(gl.names[i]);
      layout_.roles.push_back(r);
      layout_.text_columns.push_back(false);
      layout_.unit_hints[static_cast<int>(r)] = gl.unit_hints[static_cast<int>(r)];
    }
    for (const auto& d : gl.decisions) layout_.decisions.push_back(g_->path() + ": " + d);
    if (gl.has(io::Role::kTime) && gl.time_units) g_seconds_ = seconds_per(*gl.time_units);
    if (layout_.has(io::Role::kTime) && layout_.time_units)
      a_seconds_ = seconds_per(*layout_.time_units);
  }

  [[nodiscard]] const io::Layout& layout() const { return layout_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& path() const { return a_->path(); }

  bool next(io::Row& row) {
    const bool more = a_->next(row);
    if (!g_) return more;
    const bool more_g = g_->next(grow_);
    if (more != more_g)
      throw InputError(fmt::format(
          "{}: ends at line {} while {} goes on; accelerometer and gyroscope files must hold "
          "the same samples",
          more ? g_->path() : a_->path(), more ? grow_.line : row.line,
          more ? a_->path() : g_->path()));
    if (!more) return false;
    constexpr int t = static_cast<int>(io::Role::kTime);
    if (layout_.has(io::Role::kTime) && g_->layout().has(io::Role::kTime)) {
      const double ta = row.value[t] * a_seconds_, tg = grow_.value[t] * g_seconds_;
      if (std::abs(ta - tg) > 1e-6 * std::max(1.0, std::abs(ta)))
        throw InputError(fmt::format(
            "{}:{}: timestamp {:.9g} s differs from {}:{}'s {:.9g} s; accelerometer and "
            "gyroscope files must share timestamps",
            g_->path(), grow_.line, tg, a_->path(), row.line, ta));
    }
    for (int k = static_cast<int>(io::Role::kGx); k <= static_cast<int>(io::Role::kGz); ++k)
      row.value[k] = grow_.value[k];
    return true;
  }

  [[nodiscard]] std::uint64_t bytes_read() const {
    return a_->bytes_read() + (g_ ? g_->bytes_read() : 0);
  }
  [[nodiscard]] std::uint64_t file_size() const {
    return a_->file_size() + (g_ ? g_->file_size() : 0);
  }
  [[nodiscard]] std::uint64_t skipped_rows() const {
    return a_->skipped_rows() + (g_ ? g_->skipped_rows() : 0);
  }
  [[nodiscard]] const std::string& first_skip_message() const {
    return a_->skipped_rows() > 0 || !g_ ? a_->first_skip_message() : g_->first_skip_message();
  }

 private:
  std::unique_ptr<io::LogReader> a_, g_;
  io::Layout layout_;
  io::Row grow_;
  std::string source_;
  double a_seconds_ = 1.0, g_seconds_ = 1.0;
};

NoiseAnalysis analyze_rows(StillRows& reader, const NoiseAnalysisOptions& o) {
  const std::string& path = reader.path();
  const io::Layout& L = reader.layout();
  NoiseAnalysis r;
  r.source = reader.source();
  for (const auto& d : L.decisions) r.decisions.push_back(d);
  using io::Role;
  const bool has_a = L.has(Role::kAx) && L.has(Role::kAy) && L.has(Role::kAz);
  const bool has_g = L.has(Role::kGx) && L.has(Role::kGy) && L.has(Role::kGz);
  if (!has_a && !has_g)
    throw InputError(
        fmt::format("{}: no accelerometer or gyroscope columns (all three axes) recognised in '{}'",
                    path, fmt::join(L.names, ",")),
        Remedy::kNameColumns);
  const bool has_t = L.has(Role::kTime);
  const double tscale = has_t ? seconds_per(L.time_units.value_or(TimeUnits::kSeconds)) : 1.0;
  std::optional<double> rate = o.read.rate_hz;
  if (!rate && !has_t) rate = L.preamble_rate_hz;
  if (!has_t && !rate)
    throw InputError(fmt::format("{}: no time column and no rate", path), Remedy::kGiveRate);
  if (rate && has_t)
    r.decisions.push_back(
        fmt::format("rate {:g} Hz as given (timestamps only checked for gaps)", *rate));
  else if (rate)
    r.decisions.push_back(fmt::format("no time column: rate {:g} Hz{}", *rate,
                                      o.read.rate_hz ? "" : " from the preamble"));

  std::vector<std::string> names;
  std::vector<bool> is_gyro;
  if (has_a)
    for (const char* n : {"accel x", "accel y", "accel z"}) {
      names.emplace_back(n);
      is_gyro.push_back(false);
    }
  if (has_g)
    for (const char* n : {"gyro x", "gyro y", "gyro z"}) {
      names.emplace_back(n);
      is_gyro.push_back(true);
    }
  noise::AllanAccumulator acc(static_cast<int>(names.size()));

  std::vector<Eigen::Vector3d> probe_a, probe_g;
  std::optional<ToSi> to_a, to_g;
  std::vector<double> values(names.size());
  std::vector<std::size_t> late_breaks;  // confirmed breaks not yet reached by the accumulator
  auto feed = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& g) {
    std::size_t c = 0;
    if (has_a) {
      const Eigen::Vector3d s = to_a->apply(a);
      for (int k = 0; k < 3; ++k) values[c++] = s[k];
    }
    if (has_g) {
      const Eigen::Vector3d s = to_g->apply(g);
      for (int k = 0; k < 3; ++k) values[c++] = s[k];
    }
    if (!late_breaks.empty() && late_breaks.front() == acc.size()) {
      acc.break_segment();
      late_breaks.erase(late_breaks.begin());
    }
    if (o.on_sample) o.on_sample(acc.size(), values.data(), values.size());
    acc.add(values.data());
  };
  auto decide = [&] {
    if (has_a) to_a = decide_accel(o, L, probe_a, path, r.decisions);
    if (has_g) to_g = decide_gyro(o, L, probe_g, path, r.decisions);
    for (std::size_t i = 0; i < std::max(probe_a.size(), probe_g.size()); ++i)
      feed(has_a ? probe_a[i] : Eigen::Vector3d::Zero(),
           has_g ? probe_g[i] : Eigen::Vector3d::Zero());
    probe_a.clear();
    probe_g.clear();
  };

  io::Row row;
  auto v3 = [&row](Role first) {
    const int k = static_cast<int>(first);
    return Eigen::Vector3d(row.value[k], row.value[k + 1], row.value[k + 2]);
  };
  double prev_t = -std::numeric_limits<double>::infinity(), seg_t0 = 0;
  std::uint64_t prev_line = 0, rows = 0, dropped = 0;
  std::size_t seg_begin = 0;    // sample index where the current stretch starts
  double span_sum = 0;          // Σ over finished stretches of their time span [s]
  std::uint64_t steps_sum = 0;  // Σ over finished stretches of (rows − 1)
  // A long step is only a candidate gap: host arrival times (USB, serial) pause and then
  // deliver the buffered samples in a burst, and the clock catches up. A gap is a step whose
  // delay persists: checked 2·step/mean_step + 50 rows later.
  struct Candidate {
    std::size_t idx;     // sample index of the row after the step
    std::uint64_t line;  // its line
    double t_before, t_after, step, mean_step, limit;
    std::size_t decide_at;  // sample index at which to judge
  };
  std::vector<Candidate> candidates;
  auto judge = [&](const Candidate& c, double t_now, std::size_t idx_now) {
    const double expected = static_cast<double>(idx_now - c.idx + 1) * c.mean_step;
    const double behind = (t_now - c.t_before) - expected;
    if (!(behind > 0.5 * c.step)) return;
    if (!o.split_gaps)
      throw InputError(
          fmt::format(
              "{}:{}: gap of {:.4g} s in the timestamps after t = {:.3f} s (mean step {:.3g} s; "
              "the clock stays {:.3g} s behind: samples are missing); the Allan deviation needs "
              "evenly sampled data",
              path, c.line, c.step, c.t_before, c.mean_step, behind),
          Remedy::kSplitAtGaps);
    r.gaps.push_back({c.line, c.t_before, c.step});
    span_sum += c.t_before - seg_t0;
    steps_sum += c.idx - 1 - seg_begin;
    seg_begin = c.idx;
    seg_t0 = c.t_after;
    if (c.idx <= acc.size())
      acc.break_segment_at(c.idx);
    else
      late_breaks.push_back(c.idx);
  };
  while (reader.next(row)) {
    const std::size_t idx = rows;
    if (has_t) {
      const double t = row.value[static_cast<int>(Role::kTime)] * tscale;
      if (!(t > prev_t)) {
        if (!o.read.skip_bad_rows)
          throw InputError(fmt::format(
              "{}:{}: timestamp {:.9g} s is {} the previous row's ({}:{}); timestamps must "
              "increase",
              path, row.line, t, t == prev_t ? "the same as" : "before", path, prev_line));
        ++dropped;
        continue;
      }
      const std::size_t seg_rows = idx - seg_begin;
      if (seg_rows == 0) seg_t0 = t;
      if (seg_rows > 0) {
        const double step = t - prev_t;
        // Mean step so far: this stretch's once it has a few rows, else the earlier ones'.
        double mean_step = 0;
        if (seg_rows >= 20)
          mean_step = (prev_t - seg_t0) / static_cast<double>(seg_rows - 1);
        else if (steps_sum > 0)
          mean_step = span_sum / static_cast<double>(steps_sum);
        const double limit =
            o.max_gap_s > 0 ? o.max_gap_s : (mean_step > 0 ? kAllanGap.limit_s(mean_step) : 1.0);
        if (step > limit) {
          const double ms = mean_step > 0 ? mean_step : step / 25.0;
          candidates.push_back({idx, row.line, prev_t, t, step, ms, limit,
                                idx + static_cast<std::size_t>(2.0 * step / ms) + 50});
        }
      }
      while (!candidates.empty() && candidates.front().decide_at <= idx) {
        const Candidate c = candidates.front();
        candidates.erase(candidates.begin());
        judge(c, t, idx);
      }
      prev_t = t;
    }
    prev_line = row.line;
    ++rows;
    const Eigen::Vector3d a = has_a ? v3(Role::kAx) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d g = has_g ? v3(Role::kGx) : Eigen::Vector3d::Zero();
    if (!to_a && !to_g) {
      if (has_a) probe_a.push_back(a);
      if (has_g) probe_g.push_back(g);
      if (std::max(probe_a.size(), probe_g.size()) >= kUnitProbeRows) decide();
    } else {
      feed(a, g);
    }
    if (o.progress && (rows & 0xffff) == 0) o.progress(reader.bytes_read(), reader.file_size());
  }
  for (const auto& c : candidates) judge(c, prev_t, rows - 1);
  if (!to_a && !to_g) decide();
  if (o.progress) o.progress(reader.file_size(), reader.file_size());
  if (rows == 0) throw InputError(fmt::format("{}: no data rows", path));
  if (reader.skipped_rows() + dropped > 0)
    r.warnings.push_back(fmt::format(
        "skipped {} malformed rows; first: {}", reader.skipped_rows() + dropped,
        reader.skipped_rows() > 0 ? reader.first_skip_message() : "timestamp not increasing"));
  if (has_t) {
    span_sum += prev_t - seg_t0;
    steps_sum += rows - 1 - seg_begin;
  }
  if (!rate) {
    if (!(span_sum > 0)) throw DataError(fmt::format("{}: the timestamps span no time", path));
    rate = static_cast<double>(steps_sum) / span_sum;
    r.decisions.push_back(fmt::format("rate {:.6g} Hz: the mean of the timestamps", *rate));
  }
  r.samples = rows;
  r.rate_hz = *rate;
  r.duration_s = has_t ? span_sum : static_cast<double>(rows) / *rate;
  r.segments = acc.segments();
  if (!r.gaps.empty()) {
    const auto worst = std::max_element(r.gaps.begin(), r.gaps.end(),
                                        [](auto& x, auto& y) { return x.length_s < y.length_s; });
    r.warnings.push_back(fmt::format(
        "{} gaps in the timestamps, the longest {:.4g} s at {}:{}; the log was cut there into {} "
        "pieces, pooled",
        r.gaps.size(), worst->length_s, path, worst->line, r.segments));
  }
  r.memory_bytes = acc.bytes();
  r.axes = analyze_channels(acc, *rate, names, is_gyro, o.allan, o.fit);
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
  StillRows rows(path, options.read);
  return analyze_rows(rows, options);
}

NoiseAnalysis analyze_still_logs(const io::SplitPaths& paths, const NoiseAnalysisOptions& options) {
  require_valid(options, "noise analysis options");
  StillRows rows(paths, options.read);
  return analyze_rows(rows, options);
}

formats::KalibrImuNoise NoiseAnalysis::kalibr() const {
  formats::KalibrImuNoise k;
  k.update_rate_hz = rate_hz;
  std::array<formats::KalibrAxisNoise, 3> acc{}, gyr{};
  int na = 0, ng = 0;
  for (const auto& a : axes) {
    formats::KalibrAxisNoise x;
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
