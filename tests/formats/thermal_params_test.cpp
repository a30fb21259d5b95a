// PX4's TC_* and ArduPilot's INS_TCAL* parameters from a thermal fit
// (plumb/formats/thermal_params.hpp): every name in the autopilot's own definitions (kept in
// tests/data/autopilot/thermal, SOURCE.md), and each autopilot's correction formula, written
// out here from its source, applied to the written file's values, removes the simulated
// drift to within 3 sigma of the fit's reported covariance.

#include "plumb/formats/thermal_params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "plumb/core/error.hpp"
#include "plumb/io/ulog.hpp"
#include "plumb/sim/warmup_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb::formats {
namespace {

const std::string kData = std::string(PLUMB_SOURCE_DIR) + "/tests/data/autopilot/thermal/";

// name -> type ("float", "int32", "boolean") of the kept PX4 definitions.
std::map<std::string, std::string> px4_definitions() {
  std::map<std::string, std::string> d;
  std::istringstream in(test::slurp(kData + "px4_temp_comp_params.yaml"));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':'), type = line.find("type: ");
    d[line.substr(0, colon)] = line.substr(type + 6, line.find(',', type) - type - 6);
  }
  return d;
}

std::set<std::string> ardupilot_definitions() {
  std::set<std::string> d;
  std::istringstream in(test::slurp(kData + "ardupilot_tcal_params.txt"));
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') d.insert(line.substr(0, line.find(' ')));
  return d;
}

// The values as the autopilot holds them: each file's text read back to a float.
std::map<std::string, float> read_px4(const std::string& text) {
  std::map<std::string, float> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::string vehicle, component, name, value;
    std::getline(f, vehicle, '\t');
    std::getline(f, component, '\t');
    std::getline(f, name, '\t');
    std::getline(f, value, '\t');
    v[name] = std::strtof(value.c_str(), nullptr);
  }
  return v;
}

std::map<std::string, float> read_ardupilot(const std::string& text) {
  std::map<std::string, float> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#')
      v[line.substr(0, line.find(','))] = std::strtof(line.c_str() + line.find(',') + 1, nullptr);
  return v;
}

// PX4, TemperatureCompensation::calc_thermal_offsets_3D: the temperature clipped to
// [TMIN, TMAX], offset = X0 + X1·dT + X2·dT² + X3·dT³ with dT = T − TREF, in float; then
// Accelerometer/Gyroscope::Correct subtract it (and CAL_*_OFF) from the reading.
float px4_offset(const std::map<std::string, float>& p, char sensor, int axis, float t) {
  const std::string s = std::string("TC_") + sensor + "0_";
  float dt;
  if (t > p.at(s + "TMAX"))
    dt = p.at(s + "TMAX") - p.at(s + "TREF");
  else if (t < p.at(s + "TMIN"))
    dt = p.at(s + "TMIN") - p.at(s + "TREF");
  else
    dt = t - p.at(s + "TREF");
  auto x = [&](int k) { return p.at(s + "X" + std::to_string(k) + "_" + std::to_string(axis)); };
  const float dt2 = dt * dt, dt3 = dt2 * dt;
  return x(0) + x(1) * dt + x(2) * dt2 + x(3) * dt3;
}

// ArduPilot, AP_InertialSensor::TCal::polynomial_eval and correct_sensor: both temperatures
// clipped to [TMIN, TMAX], tmid = (TMAX + TMIN)/2, poly(d) = (c1 + (c2 + c3·d)·d)·d·1e-6, and
// the reading v becomes v − poly(T − tmid) + poly(T_cal − tmid), before INS_*OFFS.
float ardupilot_correction(const std::map<std::string, float>& p, const char* sensor, int axis,
                           float t, float t_cal) {
  const float tmin = p.at("INS_TCAL1_TMIN"), tmax = p.at("INS_TCAL1_TMAX");
  t = std::clamp(t, tmin, tmax);
  t_cal = std::clamp(t_cal, tmin, tmax);
  const float tmid = (tmax + tmin) * 0.5f;
  const std::string a = std::string(1, "XYZ"[axis]);
  auto c = [&](int k) {
    return p.at("INS_TCAL1_" + std::string(sensor) + std::to_string(k) + "_" + a);
  };
  auto poly = [&](float d) { return (c(1) + (c(2) + c(3) * d) * d) * d * 1.0e-6f; };
  return poly(t - tmid) - poly(t_cal - tmid);  // what correct_sensor subtracts
}

struct Fitted {
  sim::WarmupOptions truth;
  calib::ThermalCalibration cal;
};

Fitted fitted(std::uint64_t seed) {
  Fitted f;
  f.truth.seed = seed;
  f.cal = calib::fit_thermal(sim::simulate_warmup(f.truth));
  return f;
}

ThermalExportOptions ids() {
  ThermalExportOptions o;
  o.accel_device_id = 1310988;  // a PX4 device id (bus, address, devtype), as logs hold them
  o.gyro_device_id = 2359308;
  return o;
}

TEST(ThermalParams, EveryNameIsInTheAutopilotsDefinitions) {
  const Fitted f = fitted(1);
  const auto px4 = px4_definitions();
  ASSERT_EQ(px4.size(), 34u);
  const auto params = px4_thermal_params(f.cal, ids());
  EXPECT_EQ(params.size(), 2u * 17u);
  for (const auto& p : params) {
    ASSERT_TRUE(px4.count(p.name)) << p.name;
    EXPECT_EQ(p.integer, px4.at(p.name) != "float") << p.name;
  }
  const auto ap = ardupilot_definitions();
  ASSERT_EQ(ap.size(), 21u);
  const auto ap_params = ardupilot_thermal_params(f.cal, ids());
  EXPECT_EQ(ap_params.size(), 21u);
  for (const auto& p : ap_params) {
    EXPECT_TRUE(ap.count(p.name)) << p.name;
    EXPECT_TRUE(valid_autopilot_param_name(p.name)) << p.name;
  }
  const auto v = read_ardupilot(ardupilot_param_text(ap_params, {}));
  EXPECT_GE(v.at("INS_TCAL1_TMIN"), -70.f);  // the parameters' documented range
  EXPECT_LE(v.at("INS_TCAL1_TMAX"), 80.f);
}

// PX4 subtracts offset(T) and then CAL_*_OFF. The gyroscope's polynomial is the whole bias
// (CAL_GYRO_OFF then zero); the accelerometer's the change from TREF (CAL_ACC_OFF holding the
// bias at TREF, the static calibration's). What is left is the truth less the correction.
TEST(ThermalParams, Px4sFormulaRemovesTheDriftWithinThreeSigma) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Fitted f = fitted(seed);
    const auto p = read_px4(px4_params_text(px4_thermal_params(f.cal, ids()), {}));
    EXPECT_EQ(p.at("TC_A0_ID"), 1310988.f);
    EXPECT_EQ(p.at("TC_G_ENABLE"), 1.f);
    const auto& c = f.cal;
    for (int axis = 0; axis < 3; ++axis)
      for (double t = c.t_min_c; t <= c.t_max_c + 1e-9; t += (c.t_max_c - c.t_min_c) / 8) {
        const auto& g = c.gyro.axes[axis];
        const double left_g =
            f.truth.gyro_bias(t)[axis] - px4_offset(p, 'G', axis, static_cast<float>(t));
        EXPECT_LE(std::abs(left_g), 3 * g.sigma_at(t, c.t_ref_c) + 1e-6 * std::abs(g.coeffs[0]))
            << "gyro seed " << seed << " axis " << axis << " at " << t;
        const auto& a = c.accel.axes[axis];
        const double left_a = f.truth.accel_bias(t)[axis] - f.truth.accel_bias(c.t_ref_c)[axis] -
                              px4_offset(p, 'A', axis, static_cast<float>(t));
        EXPECT_LE(std::abs(left_a), 3 * a.sigma_at(t, c.t_ref_c) + 1e-6)
            << "accel seed " << seed << " axis " << axis << " at " << t;
      }
    // Beyond the sweep PX4 holds the correction at its end.
    EXPECT_EQ(px4_offset(p, 'G', 0, static_cast<float>(c.t_max_c + 20)),
              px4_offset(p, 'G', 0, p.at("TC_G0_TMAX")));
  }
}

// ArduPilot subtracts poly(T − tmid) − poly(T_cal − tmid), then the offsets calibrated at T_cal
// (INS_ACCOFFS, the gyroscope's at boot): what is left is b(T) − b(T_cal) less that. Its sigma
// is the fit's covariance along the difference of the powers.
TEST(ThermalParams, ArduPilotsFormulaRemovesTheDriftWithinThreeSigma) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Fitted f = fitted(seed);
    const auto p = read_ardupilot(ardupilot_param_text(ardupilot_thermal_params(f.cal, ids()), {}));
    const auto& c = f.cal;
    const double t_cal = c.t_min_c + 3.0;  // where the offsets were calibrated
    for (int axis = 0; axis < 3; ++axis)
      for (double t = c.t_min_c; t <= c.t_max_c + 1e-9; t += (c.t_max_c - c.t_min_c) / 8) {
        Eigen::Vector4d g;
        for (int k = 0; k < 4; ++k)
          g[k] = std::pow(t - c.t_ref_c, k) - std::pow(t_cal - c.t_ref_c, k);
        for (const Sensor s : {Sensor::kGyro, Sensor::kAccel}) {
          const bool gyro = s == Sensor::kGyro;
          const auto& ax = (gyro ? c.gyro : c.accel).axes[axis];
          const double sigma = std::sqrt(g.dot(ax.covariance * g));
          const Eigen::Vector3d b = gyro ? f.truth.gyro_bias(t) : f.truth.accel_bias(t);
          const Eigen::Vector3d b_cal = gyro ? f.truth.gyro_bias(t_cal) : f.truth.accel_bias(t_cal);
          const double left =
              b[axis] - b_cal[axis] -
              ardupilot_correction(p, gyro ? "GYR" : "ACC", axis, static_cast<float>(t),
                                   static_cast<float>(t_cal));
          EXPECT_LE(std::abs(left), 3 * sigma + 1e-6)
              << to_string(s) << " seed " << seed << " axis " << axis << " at " << t;
        }
      }
  }
}

TEST(ThermalParams, Px4NeedsTheDeviceIds) {
  const Fitted f = fitted(1);
  try {
    px4_thermal_params(f.cal, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("TC_A0_ID"), std::string::npos) << e.what();
  }
}

TEST(ThermalParams, ArduPilotRefusesASweepItWouldNotApply) {
  sim::WarmupOptions o;
  o.temp_start_c = -35;
  o.temp_end_c = 10;
  const auto cal = calib::fit_thermal(sim::simulate_warmup(o));
  ASSERT_LT(cal.t_ref_c, 0);
  try {
    ardupilot_thermal_params(cal, ids());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("at or below 0 degC"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(px4_thermal_params(cal, ids()).empty());  // PX4 has no such limit
}

// A ULog read from its raw topics names the devices PX4 matches TC_A0_ID and TC_G0_ID against
// (here as `plumb inspect` and @foxglove/ulog list them); other logs name none.
TEST(ThermalParams, TheDeviceIdsComeFromTheUlogsRawTopics) {
  PLUMB_REQUIRE_DATA(path, "px4_ulog/sample_log_small.ulg");
  io::ReadOptions r;
  r.topic = "sensor_accel:0";
  const auto ids = thermal_ids_of(path, io::read_ulog(path, r));
  EXPECT_EQ(ids.accel_device_id, 2424842u);
  EXPECT_EQ(ids.gyro_device_id, 2424842u);
  const auto none = thermal_ids_of(path, io::read_ulog(path));  // sensor_combined: no device
  EXPECT_EQ(none.accel_device_id, 0u);
}

}  // namespace
}  // namespace plumb::formats
