// Thermal calibration (plumb/calib/thermal_fit.hpp) on simulated still warm-ups with known
// bias polynomials, white noise and a bias random walk: the curves recovered within 3 sigma of
// the reported covariance, the sigma honest over many seeds, and the refusals.

#include "plumb/calib/thermal_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/sim/warmup_simulator.hpp"

namespace plumb::calib {
namespace {

// Temperatures across the fitted sweep, its ends included.
std::vector<double> sweep_points(const ThermalCalibration& c, int n = 5) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(c.t_min_c + (c.t_max_c - c.t_min_c) * i / (n - 1));
  return t;
}

// The fitted curve's error against the truth at t_c, and its sigma. The accelerometer's fit is
// relative (its change from T_ref), so is the truth it is held against.
struct Error {
  double error, sigma;
};
Error error_at(const ThermalCalibration& c, const sim::WarmupOptions& o, Sensor s, int axis,
               double t_c) {
  const ThermalSensor& f = s == Sensor::kGyro ? c.gyro : c.accel;
  const auto& ax = f.axes[static_cast<std::size_t>(axis)];
  const double truth = s == Sensor::kGyro ? o.gyro_bias(t_c)[axis]
                                          : o.accel_bias(t_c)[axis] - o.accel_bias(c.t_ref_c)[axis];
  return {ax.value_at(t_c, c.t_ref_c) - truth, ax.sigma_at(t_c, c.t_ref_c)};
}

TEST(ThermalFit, RecoversTheTruthWithinThreeSigma) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    sim::WarmupOptions o;
    o.seed = seed;
    const ThermalCalibration c = fit_thermal(sim::simulate_warmup(o));
    ASSERT_TRUE(c.gyro.fitted) << c.gyro.refusal;
    ASSERT_TRUE(c.accel.fitted) << c.accel.refusal;
    EXPECT_EQ(c.still_windows, c.windows);
    EXPECT_NEAR(c.t_ref_c, 0.5 * (c.t_min_c + c.t_max_c), 1e-12);
    for (const Sensor s : {Sensor::kGyro, Sensor::kAccel})
      for (int axis = 0; axis < 3; ++axis) {
        for (const double t : sweep_points(c)) {
          const auto e = error_at(c, o, s, axis, t);
          EXPECT_LE(std::abs(e.error), 3 * e.sigma)
              << "seed " << seed << " sensor " << to_string(s) << " axis " << axis << " at " << t;
        }
        const auto& ax = (s == Sensor::kGyro ? c.gyro : c.accel).axes[axis];
        EXPECT_LT(ax.rmse_after, 0.2 * ax.rmse_before) << to_string(s) << " axis " << axis;
      }
    EXPECT_EQ(c.accel.axes[0].coeffs[0], 0.0);  // relative: gravity and offset are the static's
  }
}

// Over 60 seeds the truth falls within 2 sigma about 95 % of the time at each temperature: 360
// independent trials (3 axes, 2 sensors, independent noise), so the fraction's standard error
// is 1.15 %; the bound is 3 of them either side (0.916 .. 0.984).
TEST(ThermalFitUncertainty, TwoSigma) {
  const int seeds = 60;
  std::vector<int> inside(3, 0);
  int trials = 0;
  for (int seed = 100; seed < 100 + seeds; ++seed) {
    sim::WarmupOptions o;
    o.seed = static_cast<std::uint64_t>(seed);
    const ThermalCalibration c = fit_thermal(sim::simulate_warmup(o));
    const std::vector<double> temps = sweep_points(c, 3);
    for (const Sensor s : {Sensor::kGyro, Sensor::kAccel})
      for (int axis = 0; axis < 3; ++axis) {
        ++trials;
        for (std::size_t i = 0; i < temps.size(); ++i) {
          // The accelerometer's relative curve is zero with zero sigma at T_ref: its ends only.
          const double t =
              s == Sensor::kAccel && i == 1 ? temps[0] + 0.25 * (temps[2] - temps[0]) : temps[i];
          const auto e = error_at(c, o, s, axis, t);
          inside[i] += std::abs(e.error) <= 2 * e.sigma;
        }
      }
  }
  const double se = std::sqrt(0.95 * 0.05 / trials);
  for (std::size_t i = 0; i < inside.size(); ++i) {
    const double f = static_cast<double>(inside[i]) / trials;
    EXPECT_NEAR(f, 0.95, 3 * se) << "temperature point " << i << ": " << inside[i] << " of "
                                 << trials;
  }
}

TEST(ThermalFit, RefusesANarrowSweepWithItsReason) {
  sim::WarmupOptions o;
  o.temp_start_c = 30;
  o.temp_end_c = 36;
  o.duration_s = 900;
  try {
    fit_thermal(sim::simulate_warmup(o));
    FAIL() << "a sweep of under 6 K was fitted";
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("simulated warm-up: the still windows' temperature spans"), std::string::npos)
        << m;
    EXPECT_NE(m.find("at least 10 K"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(ThermalFit, RefusesTooFewTemperatureBinsForTheOrder) {
  sim::WarmupOptions o;
  o.temp_start_c = 30.5;  // to 34.0 degC: the 1-K bins 30, 31, 32 and 33
  o.temp_end_c = 34.5;
  ThermalFitOptions f;
  f.min_span_k = 2;  // the span passes; four 1-K bins do not hold a cubic (needs 5)
  try {
    fit_thermal(sim::simulate_warmup(o), f);
    FAIL() << "a cubic was fitted to four temperature bins";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("4 distinct 1-K temperature bins"), std::string::npos)
        << e.what();
  }
  f.order = 2;  // four bins hold a quadratic
  EXPECT_TRUE(fit_thermal(sim::simulate_warmup(o), f).gyro.fitted);
}

TEST(ThermalFit, RefusesALogWithoutTemperature) {
  sim::WarmupOptions o;
  o.duration_s = 300;
  io::ImuLog log = sim::simulate_warmup(o);
  log.temp_c.clear();
  try {
    fit_thermal(log);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no temperature column"), std::string::npos);
    EXPECT_EQ(e.remedy(), Remedy::kGiveTemperature);
  }
}

TEST(ThermalFit, RefusesASensorThatMoved) {
  sim::WarmupOptions o;
  io::ImuLog log = sim::simulate_warmup(o);
  // Turning back and forth (0.5 Hz, 30 deg/s) through the middle 60 % of the log.
  const double t0 = 0.2 * o.duration_s, t1 = 0.8 * o.duration_s;
  for (std::size_t k = 0; k < log.size(); ++k)
    if (log.t_s[k] > t0 && log.t_s[k] < t1) {
      const double w = 0.52 * std::sin(M_PI * log.t_s[k]);
      log.gyro_raw[k].z() += w;
      log.accel_raw[k].x() += 2.0 * w;
    }
  try {
    fit_thermal(log);
    FAIL() << "a log that moved was fitted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("the sensor moved"), std::string::npos) << e.what();
  }
}

// Two still orientations joined by a turn: the gyroscope's curve is one, the accelerometer's
// change with temperature is shared by both, gravity (a constant per orientation) apart.
TEST(ThermalFit, TwoOrientationsShareTheCurve) {
  sim::WarmupOptions o;
  o.seed = 5;
  io::ImuLog log = sim::simulate_warmup(o);
  const double turn = 0.55 * o.duration_s;
  for (std::size_t k = 0; k < log.size(); ++k) {
    if (std::abs(log.t_s[k] - turn) < 15) log.gyro_raw[k].x() += 0.3 * std::sin(log.t_s[k]);
    if (log.t_s[k] > turn) log.accel_raw[k] += Eigen::Vector3d(0.3, 6.93, -6.92) - o.gravity;
  }
  const ThermalCalibration c = fit_thermal(log);
  EXPECT_EQ(c.accel.intervals, 2);
  EXPECT_LT(c.still_windows, c.windows);
  for (const Sensor s : {Sensor::kGyro, Sensor::kAccel})
    for (int axis = 0; axis < 3; ++axis)
      for (const double t : sweep_points(c)) {
        const auto e = error_at(c, o, s, axis, t);
        EXPECT_LE(std::abs(e.error), 3 * e.sigma)
            << to_string(s) << " axis " << axis << " at " << t;
      }
}

TEST(ThermalFit, AGyroscopeWithoutUnitsIsNotFitted) {
  sim::WarmupOptions o;
  o.duration_s = 1200;
  io::ImuLog log = sim::simulate_warmup(o);
  log.gyro_units.reset();
  const ThermalCalibration c = fit_thermal(log);
  EXPECT_FALSE(c.gyro.fitted);
  EXPECT_NE(c.gyro.refusal.find("gyroscope units not stated"), std::string::npos);
  EXPECT_TRUE(c.accel.fitted);
}

}  // namespace
}  // namespace plumb::calib
