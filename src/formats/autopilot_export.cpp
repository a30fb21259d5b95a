#include "plumb/formats/autopilot_export.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <utility>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::formats {
namespace {

const char* const kAxes[3] = {"X", "Y", "Z"};

// 26 unit vectors: the faces, edges and corners of a cube, so every axis, every pair of axes
// and every octant is among the directions a cost is computed over.
std::vector<Eigen::Vector3d> directions() {
  std::vector<Eigen::Vector3d> d;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) d.push_back(Eigen::Vector3d(x, y, z).normalized());
  return d;
}

std::string vec_text(const Eigen::Vector3d& v) {
  return fmt::format("[{:.4g}, {:.4g}, {:.4g}]", v[0], v[1], v[2]);
}

// The documented range of the parameters plumb writes (tests/data/autopilot keeps the
// definitions they come from); nullopt where the definition gives none.
std::optional<std::pair<double, double>> documented_range(Autopilot t, const std::string& name) {
  auto ends_with = [&](const char* s) {
    const std::string e(s);
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (t == Autopilot::kPx4) {
    if (ends_with("SCALE")) return std::pair{0.1, 3.0};
    return std::nullopt;
  }
  if (name.rfind("INS_ACC", 0) == 0 && name.find("OFFS") != std::string::npos)
    return std::pair{-3.5, 3.5};
  if (name.rfind("INS_ACC", 0) == 0 && name.find("SCAL") != std::string::npos)
    return std::pair{0.8, 1.2};
  if (name.rfind("COMPASS_OFS", 0) == 0) return std::pair{-400.0, 400.0};
  if (name.rfind("COMPASS_SCALE", 0) == 0) return std::pair{0.0, 1.3};
  return std::nullopt;
}

struct Builder {
  AutopilotExport& out;
  void add(std::string name, double value, bool integer = false) {
    if (const auto r = documented_range(out.target, name);
        r && (value < r->first || value > r->second))
      out.warnings.push_back(fmt::format(
          "{} = {:.6g} is outside the range its definition documents ({} .. {}); the ground "
          "station may refuse or clamp it",
          name, value, r->first, r->second));
    out.params.push_back({std::move(name), value, integer});
  }
  // One parameter per axis, named by PX4's pattern (instance, axis) or ArduPilot's (suffix,
  // axis): ArduPilot numbers its second and third sensor 2 and 3, its first not at all.
  void axes(const AutopilotExportOptions& o, std::string_view px4, std::string_view ardupilot,
            const Eigen::Vector3d& v) {
    const std::string sfx = o.instance == 0 ? "" : std::to_string(o.instance + 1);
    for (int i = 0; i < 3; ++i)
      add(o.target == Autopilot::kPx4 ? fmt::format(fmt::runtime(px4), o.instance, kAxes[i])
                                      : fmt::format(fmt::runtime(ardupilot), sfx, kAxes[i]),
          v[i]);
  }
};

[[noreturn]] void refuse_units(const std::string& source, const char* sensor, const char* units,
                               Autopilot t) {
  throw InputError(fmt::format(
      "{}: the {} is calibrated from readings in {}; {}'s calibration parameters apply to its "
      "sensor topics, which are in SI units already (m/s^2, rad/s, gauss): calibrate readings "
      "in physical units (the autopilot's raw sensor messages)",
      source, sensor, units, t == Autopilot::kPx4 ? "PX4" : "ArduPilot"));
}

// ---- accelerometer ----

void accel_block(const models::AccelBlock& blk, const AutopilotExportOptions& o,
                 AutopilotExport& out, const std::string& source) {
  const auto& m = blk.model;
  if (m.input_units == AccelUnits::kCounts || m.output_units == AccelUnits::kCounts)
    refuse_units(source, "accelerometer", "raw counts", o.target);
  const double k_in = accel_factor(m.input_units, AccelUnits::kMetersPerSecond2);
  const double k_out = accel_factor(m.output_units, AccelUnits::kMetersPerSecond2);
  // a_si = k_out·T·S·(raw_si/k_in − b): offset k_in·b, scale (k_out/k_in)·s.
  const Eigen::Vector3d offset = k_in * m.bias;
  const Eigen::Vector3d scale = (k_out / k_in) * m.scale;
  Builder b{out};
  b.axes(o, "CAL_ACC{}_{}OFF", "INS_ACC{}OFFS_{}", offset);
  b.axes(o, "CAL_ACC{}_{}SCALE", "INS_ACC{}SCAL_{}", scale);
  out.decisions.push_back(
      "accelerometer: offsets b and scales diag(S) of a = T*S*(raw - b) kept (the projection: the "
      "calibration file keeps no pose means to refit the restricted model on)");

  // What T (and an extended model's terms) cost: the full model's reading of g at each
  // direction against the held parameters' reading of the same raw sample.
  std::string term =
      fmt::format("non-orthogonality T [t_yx, t_zx, t_zy] = {}", vec_text(m.nonorthogonality));
  if (!m.linear())
    term += fmt::format(" and the {} model's terms {} (evaluated at its reference temperature)",
                        to_string(m.kind), vec_text(m.extra_params().head<3>()));
  const bool fit_si = blk.fit && blk.fit->units != AccelUnits::kCounts;
  const double g_out = fit_si && blk.fit->gravity > 0
                           ? blk.fit->gravity * accel_factor(blk.fit->units, m.output_units)
                           : kStandardGravity / k_out;
  double sum_norm = 0, sum_vec = 0, worst_deg = 0;
  const auto dirs = directions();
  for (const auto& u : dirs) {
    const Eigen::Vector3d a_full = g_out * u;
    const Eigen::Vector3d raw = m.invert(a_full, kNoTemperature);
    const Eigen::Vector3d a_held = m.scale.cwiseProduct(raw - m.bias);
    sum_norm += std::pow(k_out * (a_held.norm() - a_full.norm()), 2);
    sum_vec += (k_out * (a_held - a_full)).squaredNorm();
    const double c = std::clamp(a_held.normalized().dot(u), -1.0, 1.0);
    worst_deg = std::max(worst_deg, std::acos(c) * kDegPerRad);
  }
  const double nd = static_cast<double>(dirs.size());
  std::string fit_note;
  if (fit_si)
    fit_note = fmt::format(
        "; the full model's own fit: {:.3g} m/s^2 over {} poses",
        blk.fit->rmse_after * accel_factor(blk.fit->units, AccelUnits::kMetersPerSecond2),
        blk.fit->poses);
  const bool nothing = m.linear() && m.nonorthogonality.isZero(0.0);
  if (nothing) return;
  out.dropped.push_back({"accelerometer", term, std::sqrt(sum_norm / nd), "m/s^2",
                         "RMS of |a| - g over 26 directions at |g|" + fit_note});
  out.dropped.push_back({"accelerometer", term, std::sqrt(sum_vec / nd), "m/s^2",
                         "RMS vector error of a over the same directions"});
  out.dropped.push_back({"accelerometer", term, worst_deg, "deg",
                         "largest tilt error: the angle between the two readings of g"});
  if (m.needs_temperature())
    out.dropped.push_back(
        {"accelerometer",
         fmt::format("bias temperature coefficients {} per K", vec_text(m.bias_temp)),
         10.0 * k_in * m.bias_temp.norm(), "m/s^2", "bias change over 10 K from the reference"});
}

// ---- gyroscope ----

void gyro_block(const models::GyroBlock& blk, const AutopilotExportOptions& o, AutopilotExport& out,
                const std::string& source) {
  const auto& m = blk.model;
  if (m.input_units == GyroUnits::kCounts || m.output_units == GyroUnits::kCounts)
    refuse_units(source, "gyroscope", "raw counts", o.target);
  const double k_in = gyro_factor(m.input_units, GyroUnits::kRadPerSecond);
  const double k_out = gyro_factor(m.output_units, GyroUnits::kRadPerSecond);
  const Eigen::Vector3d offset = k_in * m.bias;
  Builder b{out};
  b.axes(o, "CAL_GYRO{}_{}OFF", "INS_GYR{}OFFS_{}", offset);
  out.decisions.push_back(
      "gyroscope: the bias b of w = M*(raw - b) kept; neither autopilot holds a gyroscope "
      "scale, non-orthogonality or misalignment");
  // w_held = raw − b = M_si⁻¹·w: a turn of θ about u is seen as a turn of M_si⁻¹·u·θ.
  const Eigen::Matrix3d M_si = (k_out / k_in) * m.matrix;
  const Eigen::Matrix3d E = M_si.inverse() - Eigen::Matrix3d::Identity();
  if (!E.isZero(1e-12)) {
    double worst = 0, sum = 0;
    const auto dirs = directions();
    for (const auto& u : dirs) {
      const double e = (E * u).norm() * 90.0;
      worst = std::max(worst, e);
      sum += e * e;
    }
    const auto d = m.decompose();
    const std::string term =
        fmt::format("M (scales {}, non-orthogonality {}, misalignment yaw/pitch/roll {} deg)",
                    vec_text(d.scale * (k_out / k_in)), vec_text(d.nonorthogonality),
                    vec_text(d.euler_zyx_rad * kDegPerRad));
    std::string fit_note;
    if (blk.fit)
      fit_note = fmt::format(
          "; the full model's gravity-prediction residual {:.3g} deg over {} "
          "motions",
          blk.fit->residual_after_deg, blk.fit->motions);
    out.dropped.push_back({"gyroscope", term, worst, "deg",
                           "largest rotation error of a 90 deg turn, over 26 axes" + fit_note});
    out.dropped.push_back({"gyroscope", term, std::sqrt(sum / static_cast<double>(dirs.size())),
                           "deg", "RMS rotation error of a 90 deg turn over the same axes"});
  }
  if (m.g_sensitive()) {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.g_sensitivity);
    out.dropped.push_back({"gyroscope", "g-sensitivity G",
                           svd.singularValues()[0] * kStandardGravity * k_out * kDegPerRad, "deg/s",
                           "largest rate error at rest under 1 g"});
  }
  if (m.temperature_compensated())
    out.dropped.push_back(
        {"gyroscope", fmt::format("bias temperature coefficients {} per K", vec_text(m.bias_temp)),
         10.0 * k_in * m.bias_temp.norm() * kDegPerRad, "deg/s",
         "bias change over 10 K from the reference"});
}

// ---- magnetometer ----

double gauss_per(MagUnits u) {
  switch (u) {
    case MagUnits::kGauss:
      return 1.0;
    case MagUnits::kMicroTesla:
      return 0.01;
    case MagUnits::kNanoTesla:
      return 1e-5;
    default:
      return 0.0;
  }
}

void mag_block(const models::MagBlock& blk, const AutopilotExportOptions& o, AutopilotExport& out,
               const std::string& source) {
  const auto& m = blk.model;
  const double kg = gauss_per(m.input_units);
  if (kg == 0.0)
    refuse_units(source, "magnetometer",
                 m.input_units == MagUnits::kCounts ? "raw counts" : "arbitrary units", o.target);
  // A = R·S (polar decomposition): the autopilots hold a symmetric S only.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.matrix, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0)
    throw InputError(fmt::format(
        "{}: the magnetometer matrix reflects the field (determinant < 0): an axis is wired "
        "backwards, which the autopilot's symmetric soft-iron matrix cannot hold; fix the axis "
        "(PX4: CAL_MAGn_ROT) first",
        source));
  Eigen::Matrix3d S = svd.matrixV() * svd.singularValues().asDiagonal() * svd.matrixV().transpose();
  S /= std::cbrt(S.determinant());
  const double unit = o.target == Autopilot::kPx4 ? kg : 1000.0 * kg;  // gauss or mGauss
  const Eigen::Vector3d offset = unit * m.offset;
  Builder b{out};
  // ArduPilot's correction adds its offset: m = S·(raw + ofs).
  b.axes(o, "CAL_MAG{}_{}OFF", "COMPASS_OFS{}_{}", o.target == Autopilot::kPx4 ? offset : -offset);
  b.axes(o, "CAL_MAG{}_{}SCALE", "COMPASS_DIA{}_{}", S.diagonal());
  b.axes(o, "CAL_MAG{}_{}ODIAG", "COMPASS_ODI{}_{}", Eigen::Vector3d(S(0, 1), S(0, 2), S(1, 2)));
  const std::string sfx = o.instance == 0 ? "" : std::to_string(o.instance + 1);
  if (o.target == Autopilot::kArduPilot) b.add("COMPASS_SCALE" + sfx, 1.0);
  out.decisions.push_back(fmt::format(
      "magnetometer: hard iron h kept; the soft iron A's symmetric part S (A = R*S) scaled to "
      "determinant 1, so the field keeps its strength in {} (the geometric mean of the "
      "ellipsoid's radii, {:.4g} {})",
      o.target == Autopilot::kPx4 ? "gauss" : "milligauss",
      unit * m.field_norm / std::cbrt(svd.singularValues().prod()),
      o.target == Autopilot::kPx4 ? "gauss" : "mGauss"));
  if (o.target == Autopilot::kArduPilot)
    out.decisions.push_back(
        "magnetometer: COMPASS_SCALE set to 1 so the soft-iron matrix alone scales the field");
  const double angle = Eigen::AngleAxisd(R).angle() * kDegPerRad;
  if (angle > 1e-9)
    out.dropped.push_back(
        {"magnetometer",
         m.aligned_to_accelerometer ? "rotation into the accelerometer frame R (A = R*S)"
                                    : "the antisymmetric part of A (its rotation R, A = R*S)",
         angle, "deg", "direction error of every reading (the rotation's angle)"});
}

void add_id(Builder& b, const AutopilotExportOptions& o, const char* px4_name,
            std::optional<std::uint32_t> id, const char* sensor, const std::string& source) {
  if (o.target != Autopilot::kPx4) return;
  if (!id)
    throw InputError(fmt::format(
        "{}: no device id for the {} (PX4 uses a CAL_{}{}_* block only when its _ID is the "
        "sensor's device id): give --device-id (plumb inspect LOG.ulg lists them)",
        source, sensor, px4_name, o.instance));
  // PX4 stores the 32-bit id in an INT32 parameter: the same bits, read as signed.
  b.add(fmt::format("CAL_{}{}_ID", px4_name, o.instance),
        static_cast<double>(static_cast<std::int32_t>(*id)), true);
}

}  // namespace

const char* to_string(Autopilot a) { return a == Autopilot::kPx4 ? "px4" : "ardupilot"; }

AutopilotExport export_for_autopilot(const models::ImuCalibration& cal,
                                     const AutopilotExportOptions& o, const std::string& source) {
  const int max_instance = o.target == Autopilot::kPx4 ? 3 : 2;
  if (o.instance < 0 || o.instance > max_instance)
    throw InputError(fmt::format("{}: instance {} is out of range for {} (0 .. {})", source,
                                 o.instance, to_string(o.target), max_instance));
  if (!cal.accelerometer && !cal.gyroscope && !cal.magnetometer)
    throw InputError(fmt::format("{}: no sensor block to export", source));
  AutopilotExport out;
  out.target = o.target;
  Builder b{out};
  if (cal.accelerometer) {
    add_id(b, o, "ACC", o.accel_device_id, "accelerometer", source);
    accel_block(*cal.accelerometer, o, out, source);
  }
  if (cal.gyroscope) {
    add_id(b, o, "GYRO", o.gyro_device_id, "gyroscope", source);
    gyro_block(*cal.gyroscope, o, out, source);
  }
  if (cal.magnetometer) {
    add_id(b, o, "MAG", o.mag_device_id, "magnetometer", source);
    mag_block(*cal.magnetometer, o, out, source);
  }
  if (o.target == Autopilot::kArduPilot) {
    auto id_note = [&](const char* what, std::optional<std::uint32_t> id) {
      if (id)
        out.decisions.push_back(fmt::format(
            "{} device id {} (ArduPilot's _ID parameters are read-only: check that instance "
            "{} has it)",
            what, *id, o.instance + 1));
    };
    if (cal.accelerometer) id_note("accelerometer", o.accel_device_id);
    if (cal.gyroscope) id_note("gyroscope", o.gyro_device_id);
    if (cal.magnetometer) id_note("magnetometer", o.mag_device_id);
  }
  return out;
}

std::string autopilot_file_text(const AutopilotExport& e, const std::vector<std::string>& header) {
  std::vector<std::string> lines = header;
  for (const auto& d : e.decisions) lines.push_back(d);
  if (e.dropped.empty()) lines.push_back("nothing of the calibration is left out");
  for (const auto& d : e.dropped)
    lines.push_back(
        fmt::format("left out: {}: {}: {:.4g} {} ({})", d.sensor, d.term, d.cost, d.unit, d.how));
  for (const auto& w : e.warnings) lines.push_back("warning: " + w);
  return e.target == Autopilot::kPx4 ? px4_params_text(e.params, lines)
                                     : ardupilot_param_text(e.params, lines);
}

}  // namespace plumb::formats
