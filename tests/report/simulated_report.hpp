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
#include "support/protocol_options.hpp"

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
  sim::ProtocolOptions o = physical_protocol(100, poses, 5);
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
