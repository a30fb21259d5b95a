// Calibrations as PX4 and ArduPilot parameters: every parameter in the autopilots' own
// definitions (tests/data/autopilot), and the parameters applied with each autopilot's own
// correction, written out here from its source, reproduce plumb's corrected readings within
// the cost the export states for what it left out.

#include "plumb/formats/autopilot_export.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::formats {
namespace {

struct Definition {
  std::string type, unit;
  std::optional<double> min, max;
};

// name -> definition; PX4's `${i}` names expanded for instances 0..3.
std::map<std::string, Definition> definitions(const std::string& file) {
  std::ifstream in(std::string(PLUMB_SOURCE_DIR) + "/tests/data/autopilot/" + file);
  EXPECT_TRUE(in) << file;
  std::map<std::string, Definition> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    f.resize(6);
    Definition d{f[1], f[2], {}, {}};
    if (!f[3].empty()) d.min = std::stod(f[3]);
    if (!f[4].empty()) d.max = std::stod(f[4]);
    const auto at = f[0].find("${i}");
    if (at == std::string::npos) {
      out[f[0]] = d;
    } else {
      for (int i = 0; i < 4; ++i)
        out[f[0].substr(0, at) + std::to_string(i) + f[0].substr(at + 4)] = d;
    }
  }
  return out;
}

// What the file holds for the autopilot: the value read back as the float it keeps.
std::map<std::string, double> values(const AutopilotExport& e) {
  std::map<std::string, double> v;
  for (const auto& p : e.params)
    v[p.name] = static_cast<double>(std::strtof(autopilot_value_text(p).c_str(), nullptr));
  return v;
}

// A calibration in physical units with every term the autopilots cannot hold.
models::ImuCalibration full_calibration(bool aligned_mag) {
  models::ImuCalibration c;
  models::AccelBlock a;
  a.model.input_units = AccelUnits::kMetersPerSecond2;
  a.model.output_units = AccelUnits::kMetersPerSecond2;
  a.model.bias << 0.12, -0.31, 0.25;
  a.model.scale << 1.004, 0.997, 1.011;
  a.model.nonorthogonality << 0.004, -0.006, 0.002;
  c.accelerometer = a;
  models::GyroBlock g;
  g.model.bias << 0.011, -0.004, 0.007;
  g.model.matrix << 1.006, 0.003, -0.002, -0.004, 0.995, 0.005, 0.001, -0.003, 1.01;
  c.gyroscope = g;
  models::MagBlock m;
  m.model.input_units = MagUnits::kGauss;
  m.model.offset << 0.08, -0.12, 0.21;
  Eigen::Matrix3d S;
  S << 2.1, 0.05, -0.03, 0.05, 1.9, 0.02, -0.03, 0.02, 2.3;
  m.model.matrix = S;
  if (aligned_mag) {
    m.model.matrix = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 2, 3).normalized()) * S;
    m.model.aligned_to_accelerometer = true;
  }
  c.magnetometer = m;
  return c;
}

AutopilotExportOptions px4(int instance = 0) {
  AutopilotExportOptions o;
  o.target = Autopilot::kPx4;
  o.instance = instance;
  o.accel_device_id = 2490378;
  o.gyro_device_id = 2490378;
  o.mag_device_id = 396297;
  return o;
}

AutopilotExportOptions ardupilot(int instance = 0) {
  AutopilotExportOptions o;
  o.target = Autopilot::kArduPilot;
  o.instance = instance;
  return o;
}

double cost(const AutopilotExport& e, const std::string& sensor, const std::string& how_starts) {
  for (const auto& d : e.dropped)
    if (d.sensor == sensor && d.how.rfind(how_starts, 0) == 0) return d.cost;
  ADD_FAILURE() << "no stated cost '" << how_starts << "' for the " << sensor;
  return 0;
}

Eigen::Vector3d v3(const std::map<std::string, double>& p, const std::string& fmt_x,
                   const std::string& fmt_y, const std::string& fmt_z) {
  return {p.at(fmt_x), p.at(fmt_y), p.at(fmt_z)};
}

// The unit each written parameter must have in its definition for plumb's conversion to be
// right: PX4 m/s^2, rad/s, gauss; ArduPilot m/s/s, rad/s, milligauss; scales none.
std::string expected_unit(const std::string& name) {
  if (name.find("SCALE") != std::string::npos || name.find("SCAL_") != std::string::npos ||
      name.find("ODIAG") != std::string::npos || name.find("_DIA") != std::string::npos ||
      name.find("_ODI") != std::string::npos || name.find("_ID") != std::string::npos)
    return "";
  if (name.rfind("CAL_ACC", 0) == 0) return "m/s^2";
  if (name.rfind("CAL_GYRO", 0) == 0 || name.rfind("INS_GYR", 0) == 0) return "rad/s";
  if (name.rfind("CAL_MAG", 0) == 0) return "gauss";
  if (name.rfind("INS_ACC", 0) == 0) return "m/s/s";
  if (name.rfind("COMPASS_OFS", 0) == 0) return "milligauss";
  return "?";
}

TEST(AutopilotExport, EveryParameterWrittenIsInTheAutopilotsDefinitions) {
  for (const auto target : {Autopilot::kPx4, Autopilot::kArduPilot}) {
    const auto defs =
        definitions(target == Autopilot::kPx4 ? "px4_parameters.csv" : "ardupilot_parameters.csv");
    ASSERT_GT(defs.size(), 20u);
    for (int instance = 0; instance <= (target == Autopilot::kPx4 ? 3 : 2); ++instance) {
      const auto e = export_for_autopilot(
          full_calibration(false), target == Autopilot::kPx4 ? px4(instance) : ardupilot(instance),
          "cal.yaml");
      EXPECT_EQ(e.params.size(), target == Autopilot::kPx4 ? 3u + 3 + 3 + 3 + 9 : 6u + 3 + 10);
      EXPECT_TRUE(e.warnings.empty());
      for (const auto& p : e.params) {
        const auto it = defs.find(p.name);
        ASSERT_NE(it, defs.end()) << p.name << " is not an autopilot parameter";
        const auto& d = it->second;
        EXPECT_EQ(p.integer, d.type.rfind("int32", 0) == 0) << p.name;
        EXPECT_EQ(d.type.find("read-only"), std::string::npos) << p.name << " is read-only";
        EXPECT_EQ(d.unit, expected_unit(p.name)) << p.name;
        if (d.min) EXPECT_GE(p.value, *d.min) << p.name;
        if (d.max) EXPECT_LE(p.value, *d.max) << p.name;
      }
    }
  }
}

// PX4 src/lib/sensor_calibration/Accelerometer.hpp, Gyroscope.hpp, Magnetometer.hpp
// (033e9cee), Correct() with the rotation none, no thermal offset, no power compensation:
//   accel  (data - offset).emult(scale)
//   gyro   data - offset
//   mag    scale * (data - offset), scale = [[XSCALE, XODIAG, YODIAG], [XODIAG, YSCALE, ZODIAG],
//                                            [YODIAG, ZODIAG, ZSCALE]]  (set_offdiagonal)
struct Px4Correction {
  Eigen::Vector3d acc_off, acc_scale, gyro_off, mag_off;
  Eigen::Matrix3d mag_scale;
  explicit Px4Correction(const std::map<std::string, double>& p) {
    acc_off = v3(p, "CAL_ACC0_XOFF", "CAL_ACC0_YOFF", "CAL_ACC0_ZOFF");
    acc_scale = v3(p, "CAL_ACC0_XSCALE", "CAL_ACC0_YSCALE", "CAL_ACC0_ZSCALE");
    gyro_off = v3(p, "CAL_GYRO0_XOFF", "CAL_GYRO0_YOFF", "CAL_GYRO0_ZOFF");
    mag_off = v3(p, "CAL_MAG0_XOFF", "CAL_MAG0_YOFF", "CAL_MAG0_ZOFF");
    const auto d = v3(p, "CAL_MAG0_XSCALE", "CAL_MAG0_YSCALE", "CAL_MAG0_ZSCALE");
    const auto o = v3(p, "CAL_MAG0_XODIAG", "CAL_MAG0_YODIAG", "CAL_MAG0_ZODIAG");
    mag_scale << d[0], o[0], o[1], o[0], d[1], o[2], o[1], o[2], d[2];
  }
  Eigen::Vector3d accel(const Eigen::Vector3d& raw) const {
    return (raw - acc_off).cwiseProduct(acc_scale);
  }
  Eigen::Vector3d gyro(const Eigen::Vector3d& raw) const { return raw - gyro_off; }
  Eigen::Vector3d mag(const Eigen::Vector3d& raw) const { return mag_scale * (raw - mag_off); }
};

// ArduPilot AP_InertialSensor_Backend::_rotate_and_correct_accel / _gyro (rotations none,
// temperature calibration off): accel -= offset; accel.x *= scale.x ...; gyro -= offset.
// AP_Compass_Backend::correct_field: mag += offsets; mag *= scale_factor; mag = mat * mag,
// mat = [[DIA_X, ODI_X, ODI_Y], [ODI_X, DIA_Y, ODI_Z], [ODI_Y, ODI_Z, DIA_Z]]; milligauss.
struct ArduPilotCorrection {
  Eigen::Vector3d acc_off, acc_scale, gyro_off, ofs;
  Eigen::Matrix3d mat;
  double scale;
  explicit ArduPilotCorrection(const std::map<std::string, double>& p) {
    acc_off = v3(p, "INS_ACCOFFS_X", "INS_ACCOFFS_Y", "INS_ACCOFFS_Z");
    acc_scale = v3(p, "INS_ACCSCAL_X", "INS_ACCSCAL_Y", "INS_ACCSCAL_Z");
    gyro_off = v3(p, "INS_GYROFFS_X", "INS_GYROFFS_Y", "INS_GYROFFS_Z");
    ofs = v3(p, "COMPASS_OFS_X", "COMPASS_OFS_Y", "COMPASS_OFS_Z");
    const auto d = v3(p, "COMPASS_DIA_X", "COMPASS_DIA_Y", "COMPASS_DIA_Z");
    const auto o = v3(p, "COMPASS_ODI_X", "COMPASS_ODI_Y", "COMPASS_ODI_Z");
    mat << d[0], o[0], o[1], o[0], d[1], o[2], o[1], o[2], d[2];
    scale = p.at("COMPASS_SCALE");
  }
  Eigen::Vector3d accel(Eigen::Vector3d a) const {
    a -= acc_off;
    return a.cwiseProduct(acc_scale);
  }
  Eigen::Vector3d gyro(const Eigen::Vector3d& raw) const { return raw - gyro_off; }
  Eigen::Vector3d mag_mgauss(Eigen::Vector3d m) const {
    m += ofs;
    m *= scale;
    return mat * m;
  }
};

// Readings drawn over the sphere: the full model's corrected reading against the autopilot's
// correction of the same raw sample. The bounds are the dropped terms' effect derived from the
// model (accelerometer: |(T⁻¹ − I)·a| <= ||T⁻¹ − I||·|a|; gyroscope: ||M⁻¹ − I||·|w|;
// magnetometer: the direction changes by at most the dropped rotation's angle), plus the
// float the autopilot keeps (a relative 1e-6, well above float's 6e-8).
template <typename Correction, typename MagOf>
void check_against_plumb(const models::ImuCalibration& cal, const AutopilotExport& e,
                         const Correction& ap, MagOf mag_gauss, bool aligned) {
  const auto& am = cal.accelerometer->model;
  const auto& gm = cal.gyroscope->model;
  const auto& mm = cal.magnetometer->model;
  const Eigen::Matrix3d Tinv_minus_I = am.T().inverse() - Eigen::Matrix3d::Identity();
  const double acc_gain = Eigen::JacobiSVD<Eigen::Matrix3d>(Tinv_minus_I).singularValues()[0];
  const Eigen::Matrix3d Minv_minus_I = gm.matrix.inverse() - Eigen::Matrix3d::Identity();
  const double gyro_gain = Eigen::JacobiSVD<Eigen::Matrix3d>(Minv_minus_I).singularValues()[0];
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d u = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    // accelerometer at 1 g
    const Eigen::Vector3d a = kStandardGravity * u;
    const Eigen::Vector3d a_ap = ap.accel(am.invert(a, kNoTemperature));
    EXPECT_LE((a_ap - a).norm(), acc_gain * kStandardGravity + 1e-6 * kStandardGravity);
    // gyroscope at 2 rad/s
    const Eigen::Vector3d w = 2.0 * u;
    const Eigen::Vector3d w_ap = ap.gyro(gm.invert(w, Eigen::Vector3d::Zero(), kNoTemperature));
    EXPECT_LE((w_ap - w).norm(), gyro_gain * 2.0 + 2e-6);
    // magnetometer: the direction kept (up to the dropped rotation), the strength scaled by
    // one constant
    const Eigen::Vector3d m = 1.0 * u;
    const Eigen::Vector3d m_ap = mag_gauss(ap, mm.invert(m));
    const double angle = std::acos(std::clamp(m_ap.normalized().dot(u), -1.0, 1.0));
    const double rotation = aligned ? cost(e, "magnetometer", "direction error") / kDegPerRad : 0.0;
    EXPECT_LE(angle, rotation + 2e-6);
    EXPECT_NEAR(m_ap.norm() / m.norm(), 1.0 / std::cbrt(mm.matrix.determinant()), 2e-6);
  }
  // The stated costs are what the autopilot's correction does at the 26 directions.
  double worst_tilt = 0, sum = 0;
  int n = 0;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (!x && !y && !z) continue;
        const Eigen::Vector3d u = Eigen::Vector3d(x, y, z).normalized();
        const Eigen::Vector3d a_ap = ap.accel(am.invert(kStandardGravity * u, kNoTemperature));
        sum += std::pow(a_ap.norm() - kStandardGravity, 2);
        worst_tilt = std::max(
            worst_tilt, std::acos(std::clamp(a_ap.normalized().dot(u), -1.0, 1.0)) * kDegPerRad);
        ++n;
      }
  EXPECT_NEAR(cost(e, "accelerometer", "RMS of |a| - g"), std::sqrt(sum / n), 2e-5);
  EXPECT_NEAR(cost(e, "accelerometer", "largest tilt error"), worst_tilt, 1e-3);
}

TEST(AutopilotExport, Px4CorrectionReproducesPlumbWithinTheStatedCost) {
  for (const bool aligned : {false, true}) {
    const auto cal = full_calibration(aligned);
    const auto e = export_for_autopilot(cal, px4(), "cal.yaml");
    const Px4Correction ap(values(e));
    check_against_plumb(
        cal, e, ap, [](const Px4Correction& c, const Eigen::Vector3d& raw) { return c.mag(raw); },
        aligned);
    EXPECT_EQ(values(e).at("CAL_ACC0_ID"), 2490378);
    EXPECT_EQ(values(e).at("CAL_MAG0_ID"), 396297);
  }
}

TEST(AutopilotExport, ArduPilotCorrectionReproducesPlumbWithinTheStatedCost) {
  for (const bool aligned : {false, true}) {
    const auto cal = full_calibration(aligned);
    const auto e = export_for_autopilot(cal, ardupilot(), "cal.yaml");
    const ArduPilotCorrection ap(values(e));
    check_against_plumb(
        cal, e, ap,
        [](const ArduPilotCorrection& c, const Eigen::Vector3d& raw_gauss) -> Eigen::Vector3d {
          return c.mag_mgauss(1000.0 * raw_gauss) / 1000.0;
        },
        aligned);
  }
}

// With nothing to drop the autopilot's correction is plumb's, to the float it keeps: the
// order and signs of the offsets and scales are right.
TEST(AutopilotExport, WithNothingDroppedTheCorrectionIsExact) {
  auto cal = full_calibration(false);
  cal.accelerometer->model.nonorthogonality.setZero();
  cal.gyroscope->model.matrix.setIdentity();
  for (const auto target : {Autopilot::kPx4, Autopilot::kArduPilot}) {
    const auto e =
        export_for_autopilot(cal, target == Autopilot::kPx4 ? px4() : ardupilot(), "cal.yaml");
    EXPECT_TRUE(e.dropped.empty());
    const auto p = values(e);
    const Eigen::Vector3d raw(1.3, -2.2, 9.1);
    const Eigen::Vector3d want = cal.accelerometer->model.apply(raw, kNoTemperature);
    const Eigen::Vector3d got =
        target == Autopilot::kPx4 ? Px4Correction(p).accel(raw) : ArduPilotCorrection(p).accel(raw);
    EXPECT_LT((got - want).norm(), 1e-5) << to_string(target);
  }
}

// Units: g and deg/s convert to the autopilots' SI; uT converts to gauss.
TEST(AutopilotExport, ConvertsPhysicalUnits) {
  models::ImuCalibration c;
  models::AccelBlock a;
  a.model.input_units = AccelUnits::kG;
  a.model.output_units = AccelUnits::kG;
  a.model.bias << 0.01, 0, 0;
  a.model.scale << 1.02, 1, 1;
  c.accelerometer = a;
  models::GyroBlock g;
  g.model.input_units = GyroUnits::kDegPerSecond;
  g.model.output_units = GyroUnits::kRadPerSecond;
  g.model.bias << 1.0, 0, 0;
  g.model.matrix = Eigen::Matrix3d::Identity() / kDegPerRad;
  c.gyroscope = g;
  models::MagBlock m;
  m.model.input_units = MagUnits::kMicroTesla;
  m.model.offset << 10.0, 0, 0;
  c.magnetometer = m;
  const auto p = values(export_for_autopilot(c, px4(), "cal.yaml"));
  EXPECT_NEAR(p.at("CAL_ACC0_XOFF"), 0.01 * kStandardGravity, 1e-6);
  EXPECT_NEAR(p.at("CAL_ACC0_XSCALE"), 1.02, 1e-6);
  EXPECT_NEAR(p.at("CAL_GYRO0_XOFF"), 1.0 / kDegPerRad, 1e-7);
  EXPECT_NEAR(p.at("CAL_MAG0_XOFF"), 0.1, 1e-7);
  const auto q = values(export_for_autopilot(c, ardupilot(), "cal.yaml"));
  EXPECT_NEAR(q.at("COMPASS_OFS_X"), -100.0, 1e-4);  // m = S·(raw + ofs), milligauss
}

TEST(AutopilotExport, RefusesRawCountsAndAMissingPx4DeviceId) {
  auto counts = full_calibration(false);
  counts.accelerometer->model.input_units = AccelUnits::kCounts;
  for (const auto& o : {px4(), ardupilot()}) {
    try {
      (void)export_for_autopilot(counts, o, "cal.yaml");
      ADD_FAILURE() << "raw counts exported";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("cal.yaml: the accelerometer is calibrated from readings in raw counts"),
                std::string::npos)
          << what;
      EXPECT_EQ(what.find('\n'), std::string::npos);
    }
  }
  auto mag = full_calibration(false);
  mag.magnetometer->model.input_units = MagUnits::kArbitrary;
  EXPECT_THROW((void)export_for_autopilot(mag, ardupilot(), "cal.yaml"), InputError);
  auto no_id = px4();
  no_id.gyro_device_id.reset();
  EXPECT_THROW((void)export_for_autopilot(full_calibration(false), no_id, "cal.yaml"), InputError);
  EXPECT_NO_THROW((void)export_for_autopilot(full_calibration(false), ardupilot(), "cal.yaml"));
  EXPECT_THROW((void)export_for_autopilot(full_calibration(false), ardupilot(3), "cal.yaml"),
               InputError);
}

// A calibration of PX4-corrected readings composed with the CAL_* parameters the log records
// is the calibration of the raw readings: the same corrected output for every raw sample.
TEST(AutopilotExport, CompositionWithTheLogsCalibrationIsExact) {
  const std::map<std::string, double> params = {
      {"CAL_ACC1_ID", 2490378},   {"CAL_ACC1_XOFF", 0.2},    {"CAL_ACC1_YOFF", -0.1},
      {"CAL_ACC1_ZOFF", 0.3},     {"CAL_ACC1_XSCALE", 1.01}, {"CAL_ACC1_YSCALE", 0.99},
      {"CAL_ACC1_ZSCALE", 1.002}, {"CAL_ACC1_ROT", -1},      {"CAL_GYRO0_ID", 2490378},
      {"CAL_GYRO0_XOFF", 0.01},   {"CAL_GYRO0_YOFF", -0.02}, {"CAL_GYRO0_ZOFF", 0.003},
      {"CAL_MAG2_ID", 396297},    {"CAL_MAG2_XOFF", 0.05},   {"CAL_MAG2_YOFF", 0.02},
      {"CAL_MAG2_ZOFF", -0.04},   {"CAL_MAG2_XSCALE", 1.1},  {"CAL_MAG2_YSCALE", 0.95},
      {"CAL_MAG2_ZSCALE", 1.02},  {"CAL_MAG2_XODIAG", 0.01}, {"CAL_MAG2_YODIAG", -0.02},
      {"CAL_MAG2_ZODIAG", 0.005}, {"SENS_BOARD_ROT", 0}};
  const auto rec = px4_recorded_calibration(params, "log.ulg", 2490378, 2490378, 396297);
  const auto rel = full_calibration(false);
  const auto abs = compose_with_recorded(rel, rec, "cal.yaml");
  const Px4Correction px4_applied([&] {
    std::map<std::string, double> p;
    for (const auto& [k, v] : params) {
      std::string name = k;
      for (const char* from : {"ACC1", "MAG2"})
        if (const auto at = name.find(from); at != std::string::npos) name.replace(at + 3, 1, "0");
      p[name] = v;
    }
    return p;
  }());
  const Eigen::Vector3d r(0.7, -9.5, 1.2), rg(0.3, -0.2, 0.1), rm(0.2, -0.3, 0.4);
  EXPECT_LT((abs.accelerometer->model.apply(r, kNoTemperature) -
             rel.accelerometer->model.apply(px4_applied.accel(r), kNoTemperature))
                .norm(),
            1e-12);
  EXPECT_LT(
      (abs.gyroscope->model.apply(rg, Eigen::Vector3d::Zero(), kNoTemperature) -
       rel.gyroscope->model.apply(px4_applied.gyro(rg), Eigen::Vector3d::Zero(), kNoTemperature))
          .norm(),
      1e-12);
  EXPECT_LT((abs.magnetometer->model.apply(rm) - rel.magnetometer->model.apply(px4_applied.mag(rm)))
                .norm(),
            1e-12);

  auto rotated = params;
  rotated["SENS_BOARD_ROT"] = 4;
  EXPECT_THROW(
      (void)px4_recorded_calibration(rotated, "log.ulg", 2490378, std::nullopt, std::nullopt),
      InputError);
  auto thermal = params;
  thermal["TC_A_ENABLE"] = 1;
  EXPECT_THROW(
      (void)px4_recorded_calibration(thermal, "log.ulg", 2490378, std::nullopt, std::nullopt),
      InputError);
  EXPECT_THROW((void)px4_recorded_calibration(params, "log.ulg", 1234, std::nullopt, std::nullopt),
               InputError);
}

}  // namespace
}  // namespace plumb::formats
