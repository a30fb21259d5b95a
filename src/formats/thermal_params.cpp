#include "plumb/formats/thermal_params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "plumb/core/error.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::formats {
namespace {

constexpr const char* kAxisLetter[3] = {"X", "Y", "Z"};

// The coefficient of (T - T_ref)^k, zero above the fitted order.
double coeff(const calib::ThermalSensor& s, int axis, int k) {
  const auto& c = s.axes[static_cast<std::size_t>(axis)].coeffs;
  return k < c.size() ? c[k] : 0.0;
}

void px4_sensor(std::vector<AutopilotParam>& out, const calib::ThermalCalibration& cal,
                const calib::ThermalSensor& s, char letter, int i, std::uint32_t id) {
  if (!s.fitted) return;
  if (id == 0)
    throw InputError(fmt::format(
        "PX4 applies TC_{0}{1}_* to the sensor whose device id is TC_{0}{1}_ID, and the log "
        "names no {2} device id; give it",
        letter, i, s.sensor == Sensor::kAccel ? "accelerometer" : "gyroscope"));
  const std::string p = fmt::format("TC_{}{}_", letter, i);
  out.push_back({fmt::format("TC_{}_ENABLE", letter), 1.0, true});
  out.push_back({p + "ID", static_cast<double>(static_cast<std::int32_t>(id)), true});
  out.push_back({p + "TMIN", cal.t_min_c});
  out.push_back({p + "TMAX", cal.t_max_c});
  out.push_back({p + "TREF", cal.t_ref_c});
  for (int axis = 0; axis < 3; ++axis)
    for (int k = 0; k <= 3; ++k)
      out.push_back({fmt::format("{}X{}_{}", p, k, axis), coeff(s, axis, k)});
}

}  // namespace

std::vector<AutopilotParam> px4_thermal_params(const calib::ThermalCalibration& cal,
                                               const ThermalExportOptions& o) {
  if (o.instance < 0 || o.instance > 3)
    throw InputError(
        fmt::format("PX4 holds thermal parameters for sensors 0..3, not {}", o.instance));
  std::vector<AutopilotParam> out;
  px4_sensor(out, cal, cal.accel, 'A', o.instance, o.accel_device_id);
  px4_sensor(out, cal, cal.gyro, 'G', o.instance, o.gyro_device_id);
  return out;
}

std::vector<AutopilotParam> ardupilot_thermal_params(const calib::ThermalCalibration& cal,
                                                     const ThermalExportOptions& o) {
  if (o.instance < 0 || o.instance > 2)
    throw InputError(fmt::format("ArduPilot holds INS_TCAL1..3, not INS_TCAL{}", o.instance + 1));
  // ArduPilot's correction skips the whole calibration when its mid temperature is not above
  // zero, and its parameters' documented range is -70 .. 80 degC.
  if (!(cal.t_ref_c > 0))
    throw DataError(fmt::format(
        "{}: ArduPilot applies no temperature calibration whose (TMIN + TMAX)/2 is at or below "
        "0 degC, and this one's is {:.2f} degC",
        cal.source, cal.t_ref_c));
  if (cal.t_min_c < -70 || cal.t_max_c > 80)
    throw DataError(fmt::format(
        "{}: the sweep {:.2f} .. {:.2f} degC leaves ArduPilot's TMIN/TMAX range (-70 .. 80 degC)",
        cal.source, cal.t_min_c, cal.t_max_c));
  const std::string p = fmt::format("INS_TCAL{}_", o.instance + 1);
  std::vector<AutopilotParam> out{
      {p + "ENABLE", 1.0, true}, {p + "TMIN", cal.t_min_c}, {p + "TMAX", cal.t_max_c}};
  // The parameters hold the coefficients times 1e6 (SCALE_FACTOR in ArduPilot's tempcal).
  for (const auto* s : {&cal.accel, &cal.gyro})
    for (int k = 1; k <= 3; ++k)
      for (int axis = 0; axis < 3; ++axis)
        out.push_back(
            {fmt::format("{}{}{}_{}", p, s == &cal.accel ? "ACC" : "GYR", k, kAxisLetter[axis]),
             s->fitted ? coeff(*s, axis, k) * 1e6 : 0.0});
  return out;
}

ThermalExportOptions thermal_ids_of(const std::string& path, const io::ImuLog& log) {
  ThermalExportOptions o;
  const std::string& m = log.imu_source.message;
  const std::string raw = "sensor_accel:";
  if (m.rfind(raw, 0) != 0 || !io::is_ulog(path)) return o;
  const int instance = std::atoi(m.c_str() + raw.size());
  for (const auto& t : io::list_ulog(path).topics) {
    if (t.instance != instance) continue;
    if (t.name == "sensor_accel") o.accel_device_id = t.device_id;
    if (t.name == "sensor_gyro") o.gyro_device_id = t.device_id;
  }
  return o;
}

}  // namespace plumb::formats
