#include "plumb/io/imu_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <optional>

#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::io {
namespace {

enum class Only { kAny, kAccel, kGyro, kMag };

// Columns for a headerless per-sensor file: `x y z` or `t x y z`.
std::vector<Role> sensor_columns(Only only, bool with_time) {
  std::vector<Role> r;
  if (with_time) r.push_back(Role::kTime);
  const Role first = only == Only::kGyro ? Role::kGx : only == Only::kMag ? Role::kMx : Role::kAx;
  for (int k = 0; k < 3; ++k) r.push_back(static_cast<Role>(static_cast<int>(first) + k));
  return r;
}

struct Series {
  std::vector<double> t_s;
  bool synthesised = false;
  std::vector<Eigen::Vector3d> acc, gyr, mag;
  std::vector<double> temp;
  Layout layout;
};

template <typename Units, typename Parse>
std::optional<Units> unit_hint(const Layout& layout, Role a, Role b, Role c, Parse parse) {
  for (Role r : {a, b, c}) {
    const std::string& h = layout.unit_hints[static_cast<int>(r)];
    if (h.empty()) continue;
    if (auto u = parse(h)) return u;
  }
  return std::nullopt;
}

Only only_of(SensorFile f) {
  return f == SensorFile::kGyro ? Only::kGyro : f == SensorFile::kMag ? Only::kMag : Only::kAccel;
}

// The columns of a per-sensor file for `only`, or none to keep the layout's own: without a
// header it is `t x y z` or `x y z`; with one, names like "x,y,z" or "ax,ay,az" in a gyro or
// magnetometer file are that sensor's.
std::optional<std::vector<Role>> sensor_roles(const Layout& l, Only only) {
  if (only == Only::kAny) return std::nullopt;
  if (!l.has_header && (l.roles.size() == 3 || l.roles.size() == 4))
    return sensor_columns(only, l.roles.size() == 4);
  if (l.has_header && only != Only::kAccel) {
    std::vector<Role> roles = l.roles;
    int k = 0;
    for (std::size_t i = 0; i < roles.size(); ++i)
      if (roles[i] >= Role::kAx && roles[i] <= Role::kMz && k < 3)
        roles[i] = sensor_columns(only, false)[k++];
    if (k == 3) return roles;
  }
  return std::nullopt;
}

// A per-sensor file's columns, unless `options` name them: the reader that has seen the layout
// reads them as the sensor's.
void name_sensor_columns(LogReader& reader, const ReadOptions& options, Only only) {
  if (!options.columns.empty()) return;
  if (auto roles = sensor_roles(reader.layout(), only)) {
    std::string names;
    for (Role r : *roles) names += fmt::format("{}{}", names.empty() ? "" : ",", role_name(r));
    reader.use_columns(std::move(*roles), "per-sensor file: columns read as " + names);
  }
}

Series read_series(const std::string& path, const ReadOptions& options, Only only) {
  LogReader reader(path, options);
  name_sensor_columns(reader, options, only);
  const Layout& layout = reader.layout();
  Series s;
  s.layout = layout;
  const bool has_t = layout.has(Role::kTime);
  const bool has_a = layout.has(Role::kAx) && layout.has(Role::kAy) && layout.has(Role::kAz);
  const bool has_g = layout.has(Role::kGx) && layout.has(Role::kGy) && layout.has(Role::kGz);
  const bool has_m = layout.has(Role::kMx) && layout.has(Role::kMy) && layout.has(Role::kMz);
  const bool has_temp = layout.has(Role::kTemp);
  for (auto [present, any, name] :
       {std::tuple{has_a, layout.has(Role::kAx) || layout.has(Role::kAy) || layout.has(Role::kAz),
                   "accelerometer"},
        std::tuple{has_g, layout.has(Role::kGx) || layout.has(Role::kGy) || layout.has(Role::kGz),
                   "gyroscope"},
        std::tuple{has_m, layout.has(Role::kMx) || layout.has(Role::kMy) || layout.has(Role::kMz),
                   "magnetometer"}}) {
    if (any && !present)
      throw InputError(
          fmt::format("{}:{}: only some {} axes found among the columns; name all three", path,
                      layout.first_data_line, name),
          Remedy::kNameColumns);
  }
  if (!has_a && !has_g && !has_m)
    throw InputError(
        fmt::format("{}: no accelerometer, gyroscope or magnetometer columns recognised in '{}'",
                    path, fmt::join(layout.names, ",")),
        Remedy::kNameColumns);
  const double tscale = has_t ? seconds_per(layout.time_units.value_or(TimeUnits::kSeconds)) : 1.0;
  std::optional<double> rate = options.rate_hz ? options.rate_hz : layout.preamble_rate_hz;
  if (!has_t && !rate)
    throw InputError(fmt::format("{}: no time column and no rate", path), Remedy::kNameTimeColumn);

  const std::size_t expect = reader.estimated_rows();
  s.t_s.reserve(expect);
  if (has_a) s.acc.reserve(expect);
  if (has_g) s.gyr.reserve(expect);
  if (has_m) s.mag.reserve(expect);
  if (has_temp) s.temp.reserve(expect);
  Row row;
  double prev_t = -std::numeric_limits<double>::infinity();
  std::uint64_t prev_line = 0;
  auto v3 = [&row](Role r) {
    const int k = static_cast<int>(r);
    return Eigen::Vector3d(row.value[k], row.value[k + 1], row.value[k + 2]);
  };
  std::uint64_t n = 0;
  std::uint64_t dropped_t = 0;
  while (reader.next(row)) {
    double t;
    if (has_t) {
      t = row.value[static_cast<int>(Role::kTime)] * tscale;
      if (!(t > prev_t)) {
        const std::string what = fmt::format(
            "column '{}': timestamp {:.9g} is {} the previous row's ({}:{}); timestamps must "
            "increase",
            layout.names[layout.column_of(Role::kTime)], row.value[0],
            t == prev_t ? "the same as" : "before", path, prev_line);
        if (!options.skip_bad_rows)
          throw InputError(fmt::format("{}:{}: {}", path, row.line, what));
        ++dropped_t;
        continue;
      }
    } else {
      t = static_cast<double>(n) / *rate;
    }
    prev_t = t;
    prev_line = row.line;
    s.t_s.push_back(t);
    if (has_a) s.acc.push_back(v3(Role::kAx));
    if (has_g) s.gyr.push_back(v3(Role::kGx));
    if (has_m) s.mag.push_back(v3(Role::kMx));
    if (has_temp) s.temp.push_back(row.value[static_cast<int>(Role::kTemp)]);
    ++n;
  }
  if (s.t_s.empty()) throw InputError(fmt::format("{}: no data rows", path));
  s.synthesised = !has_t;
  if (reader.skipped_rows() + dropped_t > 0)
    s.layout.decisions.push_back(fmt::format(
        "warning: skipped {} malformed rows; first: {}", reader.skipped_rows() + dropped_t,
        reader.skipped_rows() > 0 ? reader.first_skip_message() : "timestamp not increasing"));
  if (!has_t)
    s.layout.decisions.push_back(
        fmt::format("no time column: timestamps from the rate {} Hz", *rate));
  return s;
}

double mean_rate(const std::vector<double>& t) {
  if (t.size() < 2) return 0.0;
  return static_cast<double>(t.size() - 1) / (t.back() - t.front());
}

void check_gaps(const std::vector<double>& t, const std::string& what, ImuLog& log) {
  if (t.size() < 3) return;
  // The median step from every step of a log up to 65 536 steps, of evenly strided ones beyond
  // (a full selection over hours of samples cost a seventh of reading them; a regular log's
  // median is the same either way).
  const double median_step = median_step_s(t, 1 << 16);
  std::size_t gaps = 0;
  double worst = 0, at = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double step = t[i] - t[i - 1];
    if (kReadWarningGap.is_gap(step, median_step)) {
      ++gaps;
      if (step > worst) {
        worst = step;
        at = t[i - 1];
      }
    }
  }
  if (gaps > 0)
    log.warnings.push_back(
        fmt::format("{}: {} gaps in the timestamps, the longest {:.3g} s at "
                    "t = {:.3f} s (median step {:.3g} s)",
                    what, gaps, worst, at, median_step));
}

void adopt(ImuLog& log, Series& s, const std::string& path) {
  for (auto& d : s.layout.decisions) log.decisions.push_back(fmt::format("{}: {}", path, d));
  if (!log.accel_units)
    log.accel_units =
        unit_hint<AccelUnits>(s.layout, Role::kAx, Role::kAy, Role::kAz, parse_accel_units);
  if (!log.gyro_units)
    log.gyro_units =
        unit_hint<GyroUnits>(s.layout, Role::kGx, Role::kGy, Role::kGz, parse_gyro_units);
  if (!log.mag_units)
    log.mag_units = unit_hint<MagUnits>(s.layout, Role::kMx, Role::kMy, Role::kMz, parse_mag_units);
}

// Units the caller states win over the column names' hints.
void apply_unit_overrides(ImuLog& log, const ReadOptions& options) {
  if (options.accel_units) log.accel_units = options.accel_units;
  if (options.gyro_units) log.gyro_units = options.gyro_units;
  if (options.mag_units) log.mag_units = options.mag_units;
}

}  // namespace

std::unique_ptr<LogReader> open_sensor_file(const std::string& path, const ReadOptions& options,
                                            SensorFile sensor) {
  auto reader = std::make_unique<LogReader>(path, options);
  name_sensor_columns(*reader, options, only_of(sensor));
  return reader;
}

std::string_view to_string(AutopilotStage s) {
  switch (s) {
    case AutopilotStage::kRaw:
      return "before the autopilot's calibration";
    case AutopilotStage::kCorrected:
      return "after the autopilot's calibration";
    case AutopilotStage::kNotAutopilot:
      break;
  }
  return "not an autopilot's log";
}

ImuLog read_log(const std::string& path, const ReadOptions& options) {
  if (is_ulog(path)) {
    ImuLog log = read_ulog(path, options);
    check_gaps(log.t_s, path, log);
    return log;
  }
  if (is_dataflash(path)) {
    ImuLog log = read_dataflash(path, options);
    check_gaps(log.t_s, path, log);
    return log;
  }
  if (is_bag(path)) return read_bag(path, options);
  Series s = read_series(path, options, Only::kAny);
  ImuLog log;
  log.source = path;
  adopt(log, s, path);
  log.t_s = std::move(s.t_s);
  log.timestamps_synthesised = s.synthesised;
  log.accel_raw = std::move(s.acc);
  log.gyro_raw = std::move(s.gyr);
  log.temp_c = std::move(s.temp);
  if (!s.mag.empty()) {
    log.mag_t_s = log.t_s;
    log.mag_raw = std::move(s.mag);
  }
  log.rate_hz = mean_rate(log.t_s);
  if (!log.timestamps_synthesised) check_gaps(log.t_s, path, log);
  apply_unit_overrides(log, options);
  return log;
}

ImuLog read_split_logs(const SplitPaths& paths, const ReadOptions& options) {
  ImuLog log;
  std::vector<std::string> sources;
  // The files are independent until they are joined: the gyroscope's and the magnetometer's are
  // read on threads of their own while the accelerometer's is read here. Errors are reported in
  // the order of the files (each future is waited for, and rethrows, in turn).
  auto later = [&](const std::string& path, Only only) {
    return path.empty() ? std::future<Series>()
                        : std::async(std::launch::async, [&path, &options, only] {
                            return read_series(path, options, only);
                          });
  };
  std::future<Series> gyro_file = later(paths.gyro, Only::kGyro),
                      mag_file = later(paths.mag, Only::kMag);
  Series acc, gyr;
  if (!paths.accel.empty()) {
    acc = read_series(paths.accel, options, Only::kAccel);
    if (acc.acc.empty()) throw InputError(fmt::format("{}: no accelerometer columns", paths.accel));
    adopt(log, acc, paths.accel);
    sources.push_back(paths.accel);
    log.t_s = acc.t_s;
    log.timestamps_synthesised = acc.synthesised;
    log.accel_raw = std::move(acc.acc);
    log.temp_c = std::move(acc.temp);
  }
  if (!paths.gyro.empty()) {
    gyr = gyro_file.get();
    if (gyr.gyr.empty()) throw InputError(fmt::format("{}: no gyroscope columns", paths.gyro));
    adopt(log, gyr, paths.gyro);
    sources.push_back(paths.gyro);
    if (log.t_s.empty()) {
      log.t_s = gyr.t_s;
      log.timestamps_synthesised = gyr.synthesised;
    } else {
      if (gyr.t_s.size() != log.t_s.size())
        throw InputError(
            fmt::format("{}: {} rows, but {} has {}; accelerometer and gyroscope "
                        "files must hold the same samples",
                        paths.gyro, gyr.t_s.size(), paths.accel, log.t_s.size()));
      for (std::size_t i = 0; i < gyr.t_s.size(); ++i) {
        if (std::abs(gyr.t_s[i] - log.t_s[i]) > 1e-6 * std::max(1.0, std::abs(log.t_s[i])))
          throw InputError(fmt::format(
              "{}: data row {}: timestamp {:.9g} s differs from {}'s {:.9g} s; accelerometer and "
              "gyroscope files must share timestamps",
              paths.gyro, i + 1, gyr.t_s[i], paths.accel, log.t_s[i]));
      }
    }
    log.gyro_raw = std::move(gyr.gyr);
    if (log.temp_c.empty()) log.temp_c = std::move(gyr.temp);
  }
  if (!paths.mag.empty()) {
    Series mag = mag_file.get();
    if (mag.mag.empty()) throw InputError(fmt::format("{}: no magnetometer columns", paths.mag));
    adopt(log, mag, paths.mag);
    sources.push_back(paths.mag);
    log.mag_t_s = std::move(mag.t_s);
    log.mag_raw = std::move(mag.mag);
  }
  PLUMB_ENSURE(!sources.empty(), "read_split_logs needs at least one path");
  log.source = fmt::format("{}", fmt::join(sources, " + "));
  log.rate_hz = mean_rate(log.t_s.empty() ? log.mag_t_s : log.t_s);
  if (!log.timestamps_synthesised) check_gaps(log.t_s, log.source, log);
  apply_unit_overrides(log, options);
  return log;
}

}  // namespace plumb::io
