#include "plumb/io/memory_log.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "plumb/core/error.hpp"

namespace plumb::io {
namespace {

void check_length(const ImuLog& log, std::size_t n, const char* what) {
  if (n != 0 && n != log.t_s.size())
    throw InputError(fmt::format("{}: {} has {} samples, the timestamps {}", log.source, what, n,
                                 log.t_s.size()));
}

void check_finite(const ImuLog& log, const std::vector<Eigen::Vector3d>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!v[i].allFinite())
      throw InputError(
          fmt::format("{}: sample {}: {} reading is not a finite number", log.source, i, what));
}

void check_increasing(const ImuLog& log, const std::vector<double>& t, const char* what) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]))
      throw InputError(
          fmt::format("{}: sample {}: {} is not a finite number", log.source, i, what));
    if (i > 0 && !(t[i] > t[i - 1]))
      throw InputError(
          fmt::format("{}: sample {}: {} {:.9g} s is not after the one before "
                      "({:.9g} s): timestamps must increase",
                      log.source, i, what, t[i], t[i - 1]));
  }
}

template <typename Units>
void check_units(const ImuLog& log, const std::optional<Units>& have, Units expected,
                 const char* sensor) {
  if (have && *have != expected)
    throw InputError(fmt::format(
        "{}: the {} readings are in {}, but the calibration's {} takes {} (already corrected, "
        "or the wrong calibration?)",
        log.source, sensor, to_string(*have), sensor, to_string(expected)));
}

double temp_at(const ImuLog& log, std::size_t i) {
  return log.has_temp() ? log.temp_c[i] : kNoTemperature;
}

// `v` sized to `n` elements, its memory asked for in huge pages before it is first written (as
// numpy does for large arrays): on 4 KiB pages the page faults of a fresh 240 MB array cost
// several times the correction itself (2.6 s against 0.12 s for 10 million samples of two
// sensors, in a virtual machine).
template <typename T>
void size_for_bulk(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kPage = 4096;
  const auto begin = (reinterpret_cast<std::uintptr_t>(v.data()) + kPage - 1) & ~(kPage - 1);
  const auto end = reinterpret_cast<std::uintptr_t>(v.data() + n) & ~(kPage - 1);
  if (n * sizeof(T) >= (std::size_t{1} << 21) && end > begin)
    (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // a hint only
#endif
  v.resize(n);
}

template <typename T>
void copy_bulk(const std::vector<T>& in, std::vector<T>& out) {
  size_for_bulk(out, in.size());
  std::copy(in.begin(), in.end(), out.begin());
}

// out = A·in + c in one pass (Eigen's default construction leaves `out` unwritten).
void affine(const Eigen::Matrix3d& A, const Eigen::Vector3d& c,
            const std::vector<Eigen::Vector3d>& in, std::vector<Eigen::Vector3d>& out) {
  size_for_bulk(out, in.size());
  for (std::size_t i = 0; i < in.size(); ++i) out[i].noalias() = A * in[i] + c;
}

void correct_accel(const models::AccelModel& m, const ImuLog& in, ImuLog& out) {
  size_for_bulk(out.accel_raw, in.accel_raw.size());
  if (m.linear()) {  // the affine map, once: the hot path of a large log
    const Eigen::Matrix3d A = m.matrix();
    affine(A, -A * m.bias, in.accel_raw, out.accel_raw);
  } else {
    for (std::size_t i = 0; i < in.accel_raw.size(); ++i)
      out.accel_raw[i] = m.apply(in.accel_raw[i], temp_at(in, i));
  }
  out.accel_units = m.output_units;
}

// w = M·(raw − b(T)) − G·a, a the calibrated specific force in m/s² (GyroModel::apply).
void correct_gyro(const models::ImuCalibration& cal, const ImuLog& in, ImuLog& out) {
  const auto& m = cal.gyroscope->model;
  size_for_bulk(out.gyro_raw, in.gyro_raw.size());
  if (!m.g_sensitive() && !m.temperature_compensated()) {
    affine(m.matrix, -m.matrix * m.bias, in.gyro_raw, out.gyro_raw);
  } else {
    if (m.g_sensitive() && (!cal.accelerometer || !in.has_accel()))
      throw InputError(fmt::format(
          "{}: the gyroscope calibration is g-sensitive: it needs {} to correct the rates",
          in.source,
          !cal.accelerometer ? "an accelerometer block in the calibration"
                             : "the accelerometer readings in the log"));
    const models::AccelModel* am = cal.accelerometer ? &cal.accelerometer->model : nullptr;
    const double f = am ? accel_factor(am->output_units, AccelUnits::kMetersPerSecond2) : 0.0;
    for (std::size_t i = 0; i < in.gyro_raw.size(); ++i) {
      const double temp = temp_at(in, i);
      const Eigen::Vector3d a = m.g_sensitive()
                                    ? Eigen::Vector3d(f * am->apply(in.accel_raw[i], temp))
                                    : Eigen::Vector3d::Zero();
      out.gyro_raw[i] = m.apply(in.gyro_raw[i], a, temp);
    }
  }
  out.gyro_units = m.output_units;
}

void check_fits(const models::ImuCalibration& cal, const ImuLog& log) {
  const bool accel = cal.accelerometer && log.has_accel();
  const bool gyro = cal.gyroscope && log.has_gyro();
  const bool mag = cal.magnetometer && log.has_mag();
  if (!accel && !gyro && !mag)
    throw InputError(
        fmt::format("{}: none of the calibration's sensors is in this log", log.source));
  if (accel)
    check_units(log, log.accel_units, cal.accelerometer->model.input_units, "accelerometer");
  if (gyro) check_units(log, log.gyro_units, cal.gyroscope->model.input_units, "gyroscope");
  if (mag) check_units(log, log.mag_units, cal.magnetometer->model.input_units, "magnetometer");
  if (!log.has_temp() && ((accel && cal.accelerometer->model.needs_temperature()) ||
                          (gyro && cal.gyroscope->model.temperature_compensated())))
    throw InputError(
        fmt::format(
            "{}: the {} calibration follows the temperature: the log needs its "
            "temperature (none given)",
            log.source,
            accel && cal.accelerometer->model.needs_temperature() ? "accelerometer" : "gyroscope"),
        Remedy::kGiveTemperature);
}

}  // namespace

void finish_log(ImuLog& log, std::optional<double> rate_hz) {
  if (rate_hz && !(*rate_hz > 0 && std::isfinite(*rate_hz)))
    throw InputError(
        fmt::format("{}: the rate must be positive, not {:g} Hz", log.source, *rate_hz));
  if (log.t_s.empty()) {
    const std::size_t n = std::max({log.accel_raw.size(), log.gyro_raw.size(), log.temp_c.size()});
    if (n > 0 && !rate_hz)
      throw InputError(fmt::format("{}: no timestamps and no rate", log.source), Remedy::kGiveRate);
    log.t_s.resize(n);
    for (std::size_t i = 0; i < n; ++i) log.t_s[i] = static_cast<double>(i) / *rate_hz;
    log.timestamps_synthesised = n > 0;
  }
  if (log.t_s.empty() && log.mag_raw.empty())
    throw InputError(fmt::format("{}: no samples", log.source));
  check_length(log, log.accel_raw.size(), "the accelerometer");
  check_length(log, log.gyro_raw.size(), "the gyroscope");
  check_length(log, log.temp_c.size(), "the temperature");
  if (log.mag_t_s.empty() && !log.mag_raw.empty()) {
    if (log.t_s.size() != log.mag_raw.size())
      throw InputError(fmt::format(
          "{}: the magnetometer has {} samples and no timestamps of its own, the log {}",
          log.source, log.mag_raw.size(), log.t_s.size()));
    log.mag_t_s = log.t_s;
  }
  if (log.mag_t_s.size() != log.mag_raw.size())
    throw InputError(fmt::format("{}: the magnetometer has {} samples, its timestamps {}",
                                 log.source, log.mag_raw.size(), log.mag_t_s.size()));
  check_increasing(log, log.t_s, "time");
  check_increasing(log, log.mag_t_s, "magnetometer time");
  check_finite(log, log.accel_raw, "accelerometer");
  check_finite(log, log.gyro_raw, "gyroscope");
  check_finite(log, log.mag_raw, "magnetometer");
  const auto& t = log.t_s.empty() ? log.mag_t_s : log.t_s;
  log.rate_hz = t.size() < 2 ? 0.0 : static_cast<double>(t.size() - 1) / (t.back() - t.front());
}

ImuLog apply_calibration(const models::ImuCalibration& cal, const ImuLog& log) {
  check_fits(cal, log);
  const bool accel = cal.accelerometer && log.has_accel();
  const bool gyro = cal.gyroscope && log.has_gyro();
  const bool mag = cal.magnetometer && log.has_mag();
  // Everything but the readings to correct copied; those are written once, corrected.
  ImuLog out;
  out.source = log.source;
  copy_bulk(log.t_s, out.t_s);
  out.timestamps_synthesised = log.timestamps_synthesised;
  out.rate_hz = log.rate_hz;
  copy_bulk(log.temp_c, out.temp_c);
  copy_bulk(log.mag_t_s, out.mag_t_s);
  out.accel_units = log.accel_units;
  out.gyro_units = log.gyro_units;
  out.mag_units = log.mag_units;
  if (accel)
    correct_accel(cal.accelerometer->model, log, out);
  else
    copy_bulk(log.accel_raw, out.accel_raw);
  if (gyro)
    correct_gyro(cal, log, out);
  else
    copy_bulk(log.gyro_raw, out.gyro_raw);
  if (mag) {
    const auto& m = cal.magnetometer->model;
    affine(m.matrix, -m.matrix * m.offset, log.mag_raw, out.mag_raw);
    out.mag_units.reset();  // field_norm units, which MagUnits does not name
  } else {
    copy_bulk(log.mag_raw, out.mag_raw);
  }
  return out;
}

}  // namespace plumb::io
