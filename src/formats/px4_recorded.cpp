// The calibration PX4 applied to the corrected topics a log holds (its CAL_* parameters), and a
// calibration of those corrected readings composed with it into one of the raw readings.

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"
#include "plumb/formats/autopilot_export.hpp"

namespace plumb::formats {
namespace {

const char* const kAxes[3] = {"X", "Y", "Z"};
using Params = std::map<std::string, double>;

std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v[0], v[1], v[2]);
}

double value_or(const Params& p, const std::string& name, double fallback) {
  const auto it = p.find(name);
  return it == p.end() ? fallback : it->second;
}

Eigen::Vector3d triple(const Params& p, const std::string& prefix, const char* suffix,
                       double fallback) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = value_or(p, fmt::format("{}{}{}", prefix, kAxes[i], suffix), fallback);
  return v;
}

// The slot n of CAL_<kind>n_ID holding `id` (PX4 keeps up to four), or an error.
std::string slot(const Params& p, const char* kind, std::uint32_t id, const std::string& source) {
  const double want = static_cast<double>(static_cast<std::int32_t>(id));
  for (int n = 0; n < 4; ++n)
    if (value_or(p, fmt::format("CAL_{}{}_ID", kind, n), 0.0) == want && id != 0)
      return fmt::format("CAL_{}{}_", kind, n);
  throw InputError(fmt::format(
      "{}: no CAL_{}n_ID parameter holds device id {}: the log does not record the calibration "
      "PX4 applied to that sensor",
      source, kind, id));
}

// PX4 rotates each corrected sensor into the body frame (CAL_*_ROT for an external sensor,
// SENS_BOARD_ROT and the board's level trims for an internal one); the composition here holds
// no rotation, so a log with one is refused rather than composed wrongly.
void refuse_rotation(const Params& p, const std::string& prefix, const std::string& source) {
  const double rot = value_or(p, prefix + "ROT", -1.0);
  const double board = value_or(p, "SENS_BOARD_ROT", 0.0);
  double trims = 0;
  for (const char* a : {"X", "Y", "Z"})
    trims += std::fabs(value_or(p, fmt::format("SENS_BOARD_{}_OFF", a), 0.0));
  // Trims below a thousandth of a degree (logs hold 1e-6 deg, a float's rounding of zero) turn
  // a reading of g by less than 2e-4 m/s^2: nothing a calibration resolves.
  if (rot > 0 || (rot < 0 && (board != 0 || trims > 1e-3)))
    throw InputError(fmt::format(
        "{}: PX4 rotated these corrected readings into the body frame ({}ROT = {}, "
        "SENS_BOARD_ROT = {}, board trims {:.3g} deg): calibrate the raw sensor messages "
        "(--topic sensor_accel:N) instead",
        source, prefix, rot, board, trims));
}

void refuse_thermal(const Params& p, const char* enable, const char* sensor,
                    const std::string& source) {
  if (value_or(p, enable, 0.0) != 0)
    throw InputError(fmt::format(
        "{}: PX4's thermal correction of the {} was on ({} = 1), and the offsets it subtracted "
        "follow the temperature: calibrate the raw sensor messages instead",
        source, sensor, enable));
}

}  // namespace

RecordedCalibration px4_recorded_calibration(const Params& p, const std::string& source,
                                             std::optional<std::uint32_t> accel_id,
                                             std::optional<std::uint32_t> gyro_id,
                                             std::optional<std::uint32_t> mag_id) {
  RecordedCalibration r;
  if (accel_id) {
    const auto pre = slot(p, "ACC", *accel_id, source);
    refuse_rotation(p, pre, source);
    refuse_thermal(p, "TC_A_ENABLE", "accelerometer", source);
    r.accel_offset = triple(p, pre, "OFF", 0.0);
    r.accel_scale = triple(p, pre, "SCALE", 1.0);
    r.notes.push_back(fmt::format("{}XOFF.. {} m/s^2, {}XSCALE.. {}", pre, vec(*r.accel_offset),
                                  pre, vec(*r.accel_scale)));
  }
  if (gyro_id) {
    const auto pre = slot(p, "GYRO", *gyro_id, source);
    refuse_rotation(p, pre, source);
    refuse_thermal(p, "TC_G_ENABLE", "gyroscope", source);
    r.gyro_offset = triple(p, pre, "OFF", 0.0);
    r.notes.push_back(fmt::format("{}XOFF.. {} rad/s", pre, vec(*r.gyro_offset)));
  }
  if (mag_id) {
    const auto pre = slot(p, "MAG", *mag_id, source);
    refuse_rotation(p, pre, source);
    r.mag_offset = triple(p, pre, "OFF", 0.0);
    const Eigen::Vector3d d = triple(p, pre, "SCALE", 1.0), od = triple(p, pre, "ODIAG", 0.0);
    Eigen::Matrix3d S;
    S << d[0], od[0], od[1], od[0], d[1], od[2], od[1], od[2], d[2];
    r.mag_matrix = S;
    r.notes.push_back(
        fmt::format("{}XOFF.. {} gauss, {}XSCALE.., XODIAG..", pre, vec(*r.mag_offset), pre));
  }
  return r;
}

models::ImuCalibration compose_with_recorded(const models::ImuCalibration& relative,
                                             const RecordedCalibration& rec,
                                             const std::string& source) {
  models::ImuCalibration out = relative;
  if (out.accelerometer && rec.accel_offset) {
    auto& m = out.accelerometer->model;
    if (m.input_units == AccelUnits::kCounts || !m.linear())
      throw InputError(fmt::format(
          "{}: composing with the autopilot's calibration needs the linear accelerometer model on "
          "readings in physical units (this one: {} on {})",
          source, to_string(m.kind), to_string(m.input_units)));
    // a = T·S·(c/k − b), c = s0 ⊙ (r − o0)  =>  a = T·diag(s ⊙ s0 / k)·(r − o0 − k·b / s0).
    const double k = accel_factor(m.input_units, AccelUnits::kMetersPerSecond2);
    m.bias = *rec.accel_offset + (k * m.bias).cwiseQuotient(*rec.accel_scale);
    m.scale = m.scale.cwiseProduct(*rec.accel_scale) / k;
    m.input_units = AccelUnits::kMetersPerSecond2;
    out.accelerometer->sigma.reset();
    out.accelerometer->extra_sigma.reset();
  }
  if (out.gyroscope && rec.gyro_offset) {
    auto& m = out.gyroscope->model;
    if (m.input_units == GyroUnits::kCounts)
      throw InputError(fmt::format("{}: the gyroscope is calibrated from counts", source));
    // w = M·(c/k − b), c = r − o0  =>  w = (M/k)·(r − o0 − k·b).
    const double k = gyro_factor(m.input_units, GyroUnits::kRadPerSecond);
    m.bias = *rec.gyro_offset + k * m.bias;
    m.bias_temp *= k;
    m.matrix /= k;
    m.input_units = GyroUnits::kRadPerSecond;
    out.gyroscope->sigma.reset();
    out.gyroscope->bias_temp_sigma.reset();
  }
  if (out.magnetometer && rec.mag_offset) {
    auto& m = out.magnetometer->model;
    const double k = m.input_units == MagUnits::kGauss        ? 1.0
                     : m.input_units == MagUnits::kMicroTesla ? 0.01
                     : m.input_units == MagUnits::kNanoTesla  ? 1e-5
                                                              : 0.0;
    if (k == 0.0)
      throw InputError(fmt::format("{}: the magnetometer is calibrated in {}, not gauss, uT or nT",
                                   source, to_string(m.input_units)));
    // m = A·(c/k − h), c = S0·(r − o0)  =>  m = (A·S0/k)·(r − o0 − S0⁻¹·k·h).
    m.offset = *rec.mag_offset + rec.mag_matrix->inverse() * (k * m.offset);
    m.matrix = m.matrix * *rec.mag_matrix / k;
    m.input_units = MagUnits::kGauss;
    out.magnetometer->sigma.reset();
  }
  return out;
}

}  // namespace plumb::formats
