// The calibration ArduPilot applied to the readings a DataFlash log holds (its INS_* and
// COMPASS_* parameters, in PX4's form so one composition serves both), and the choice between
// the two autopilots' parameters by the log the calibration came from.

#include <fmt/format.h>

#include <cstdlib>

#include "plumb/core/error.hpp"
#include "plumb/formats/autopilot_export.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::formats {
namespace {

using Params = std::map<std::string, double>;
const char* const kAxes[3] = {"X", "Y", "Z"};

std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v[0], v[1], v[2]);
}

double value_or(const Params& p, const std::string& name, double fallback) {
  const auto it = p.find(name);
  return it == p.end() ? fallback : it->second;
}

// `pattern` with {} for the axis letter; the offsets must be in the log, the rest default.
Eigen::Vector3d triple(const Params& p, const std::string& pattern, double fallback, bool required,
                       const std::string& source) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const std::string name = fmt::format(fmt::runtime(pattern), kAxes[i]);
    if (required && !p.count(name))
      throw InputError(fmt::format(
          "{}: the log records no {} parameter, so the calibration ArduPilot applied to these "
          "readings is not known",
          source, name));
    v[i] = value_or(p, name, fallback);
  }
  return v;
}

// ArduPilot rotates the corrected readings into the body frame after its offsets and scales;
// the composition holds no rotation, so a log with one is refused rather than composed wrongly.
void refuse_rotation(const Params& p, const std::string& name, const std::string& source) {
  const double r = value_or(p, name, 0.0);
  if (r != 0)
    throw InputError(fmt::format(
        "{}: ArduPilot rotated these corrected readings into the body frame ({} = {}), which "
        "the composition with its calibration cannot undo",
        source, name, r));
}

void refuse_thermal(const Params& p, int instance, const std::string& source) {
  const std::string name = fmt::format("INS_TCAL{}_ENABLE", instance + 1);
  if (value_or(p, name, 0.0) == 1)
    throw InputError(fmt::format(
        "{}: ArduPilot's temperature calibration was on ({} = 1), and the offsets it subtracted "
        "follow the temperature, which the composition cannot undo",
        source, name));
}

// "" for the first instance, "2" and "3" after it (INS_ACC2OFFS_X, COMPASS_OFS2_X).
std::string suffix(int instance) { return instance == 0 ? "" : std::to_string(instance + 1); }

// The instance in a message name as the DataFlash reader gives it ("IMU:1", "ACC:2 + GYR:2").
std::optional<int> instance_of(const std::optional<models::LogSource>& s) {
  if (!s) return std::nullopt;
  const auto colon = s->message.find(':');
  if (colon == std::string::npos) return std::nullopt;
  return std::atoi(s->message.c_str() + colon + 1);
}

}  // namespace

RecordedCalibration ardupilot_recorded_calibration(const Params& p, const std::string& source,
                                                   std::optional<int> accel,
                                                   std::optional<int> gyro,
                                                   std::optional<int> mag) {
  RecordedCalibration r;
  for (const auto& i : {accel, gyro, mag})
    if (i && (*i < 0 || *i > 2))
      throw InputError(fmt::format("{}: ArduPilot calibrates instances 0..2, not {}", source, *i));
  if (accel || gyro) refuse_rotation(p, "AHRS_ORIENTATION", source);
  if (accel) {
    refuse_thermal(p, *accel, source);
    const std::string pre = "INS_ACC" + suffix(*accel);
    r.accel_offset = triple(p, pre + "OFFS_{}", 0.0, true, source);
    r.accel_scale = triple(p, pre + "SCAL_{}", 1.0, false, source);
    // An unset scale (0) is no scale: ArduPilot's calibrator sets them, 1 by default.
    for (int k = 0; k < 3; ++k)
      if ((*r.accel_scale)[k] == 0) (*r.accel_scale)[k] = 1.0;
    r.notes.push_back(fmt::format("{}OFFS_* {} m/s^2, {}SCAL_* {}", pre, vec(*r.accel_offset), pre,
                                  vec(*r.accel_scale)));
  }
  if (gyro) {
    refuse_thermal(p, *gyro, source);
    const std::string pre = "INS_GYR" + suffix(*gyro);
    r.gyro_offset = triple(p, pre + "OFFS_{}", 0.0, true, source);
    r.notes.push_back(fmt::format("{}OFFS_* {} rad/s", pre, vec(*r.gyro_offset)));
  }
  if (mag) {
    const std::string n = suffix(*mag);
    // An internal compass turns with the board (AHRS_ORIENTATION), an external one by its own
    // (COMPASS_EXTERNAL for the first, COMPASS_EXTERN2 and 3 after it).
    const std::string external = *mag == 0 ? "COMPASS_EXTERNAL" : "COMPASS_EXTERN" + n;
    refuse_rotation(p, value_or(p, external, 0.0) != 0 ? "COMPASS_ORIENT" + n : "AHRS_ORIENTATION",
                    source);
    const Eigen::Vector3d ofs = triple(p, "COMPASS_OFS" + n + "_{}", 0.0, true, source);
    Eigen::Vector3d d = triple(p, "COMPASS_DIA" + n + "_{}", 1.0, false, source);
    const Eigen::Vector3d od = triple(p, "COMPASS_ODI" + n + "_{}", 0.0, false, source);
    // ArduPilot takes all-zero diagonals for ones, and applies COMPASS_SCALE only when set.
    if (d.isZero()) d.setOnes();
    const double k = value_or(p, "COMPASS_SCALE" + n, 0.0);
    Eigen::Matrix3d S;
    S << d[0], od[0], od[1], od[0], d[1], od[2], od[1], od[2], d[2];
    r.mag_offset = -ofs * 1e-3;
    r.mag_matrix = k > 0 ? Eigen::Matrix3d(k * S) : S;
    r.notes.push_back(fmt::format(
        "COMPASS_OFS{0}_* {1} mGauss, COMPASS_DIA{0}_*, COMPASS_ODI{0}_*"
        "{2}",
        n, vec(ofs), k > 0 ? fmt::format(", COMPASS_SCALE{} {:g}", n, k) : std::string()));
  }
  return r;
}

RecordedCalibration recorded_calibration_of_log(const std::string& log,
                                                const models::ImuCalibration& cal,
                                                const CorrectedSensors& s) {
  if (io::is_ulog(log))
    return px4_recorded_calibration(
        io::ulog_parameters(log), log, s.accel ? s.accel_id : std::nullopt,
        s.gyro ? s.gyro_id : std::nullopt, s.mag ? s.mag_id : std::nullopt);
  if (io::is_dataflash(log)) {
    const auto imu = instance_of(cal.imu_source), mag = instance_of(cal.mag_source);
    return ardupilot_recorded_calibration(io::dataflash_parameters(log), log,
                                          s.accel ? imu : std::nullopt, s.gyro ? imu : std::nullopt,
                                          s.mag ? mag : std::nullopt);
  }
  throw InputError(fmt::format(
      "{}: not a PX4 ULog or an ArduPilot DataFlash log: the autopilot's calibration is read "
      "from the log the calibration was fitted to",
      log));
}

}  // namespace plumb::formats
