#pragma once
// A report of a simulated recording with every calibration section: the protocol simulator's
// accelerometer and gyroscope (with noise, so residuals are not all zero) and a magnetometer
// tumble whose samples are put into the same log. Shared by the report tests.

#include <cstddef>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/sim/mag_simulator.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::test {

struct SimulatedReport {
  io::ImuLog log;
  calib::AccelCalibration accel;
  calib::GyroCalibration gyro;
  calib::MagCalibration mag;
  report::ReportData data;
  std::size_t still_parts = 0;  ///< still intervals over all poses
};

inline SimulatedReport simulated_report(int poses = 20) {
  sim::ProtocolOptions o;
  o.seed = 5;
  o.rate_hz = 100;
  o.poses = poses;
  o.still_start_s = 20;
  o.hold_s = 3;
  o.move_s = 2;
  o.accel.input_units = AccelUnits::kG;
  o.accel.output_units = AccelUnits::kG;
  o.accel.scale << 1.0064, 0.9969, 0.9937;
  o.accel.bias << 0.0009, -0.0052, 0.0136;
  o.accel.nonorthogonality << -0.0156, 0.0531, 0.0034;
  o.gyro.input_units = GyroUnits::kRadPerSecond;
  o.gyro.output_units = GyroUnits::kRadPerSecond;
  o.gyro.matrix << 1.012, 0.004, -0.011, -0.006, 0.991, 0.008, 0.015, -0.003, 1.005;
  o.gyro.bias << 0.02, -0.013, 0.007;
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 1e-4;
  SimulatedReport r;
  r.log = sim::simulate_protocol(o).log;
  r.accel = calib::calibrate_accel(r.log, {});
  r.gyro = calib::calibrate_gyro(r.log, r.accel, {});
  sim::MagTumbleOptions mo;
  mo.noise = 0.004;
  mo.duration_s = 60;
  const auto tumble = sim::simulate_mag_tumble(mo);
  r.log.mag_t_s = tumble.log.mag_t_s;
  r.log.mag_raw = tumble.log.mag_raw;
  r.mag = calib::calibrate_mag(tumble.log, {});
  for (const auto& p : r.accel.poses) r.still_parts += p.parts.size();
  report::ReportOptions ro;
  ro.command = "plumb calibrate simulated.csv --report r.html";
  r.data = report::calibration_report(r.log, &r.accel, &r.gyro, &r.mag, ro);
  return r;
}

}  // namespace plumb::test
