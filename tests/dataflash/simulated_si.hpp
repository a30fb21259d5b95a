#pragma once
// The simulated protocol the DataFlash tests write: the CLI's in SI units, as an ArduPilot
// board logs it, with a warm-up and a slowly turning magnetometer field.

#include <cmath>
#include <cstdint>

#include "plumb/io/imu_log.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::io::dataflash_test {

// The CLI's simulated protocol in SI units, as an ArduPilot board logs it, with a warm-up,
// and a magnetometer sample every tenth IMU sample (a field turning slowly, in gauss).
inline ImuLog simulate_si(std::uint64_t seed) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.rate_hz = 200;
  o.poses = 24;
  o.shuffle_poses = true;
  o.gravity = 9.80665;
  o.accel.input_units = o.accel.output_units = AccelUnits::kMetersPerSecond2;
  o.accel.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937);
  o.accel.bias << 0.009, -0.05, 0.13;
  o.accel.nonorthogonality << -0.0156, 0.0531, 0.0034;
  o.gyro.input_units = o.gyro.output_units = GyroUnits::kRadPerSecond;
  o.gyro.matrix = Eigen::Matrix3d::Identity() * 1.01;
  o.gyro.bias << 0.01, -0.02, 0.005;
  o.accel_noise_density = 150e-6 * 9.80665;
  o.gyro_noise_density = 0.005 * 3.14159265358979 / 180;
  o.temp_start_c = 22;
  o.temp_end_c = 34;
  ImuLog log = sim::simulate_protocol(o).log;
  log.source = "simulated protocol";
  for (std::size_t i = 0; i < log.size(); i += 10) {
    const double a = 0.01 * static_cast<double>(i);
    log.mag_t_s.push_back(log.t_s[i]);
    log.mag_raw.emplace_back(0.21 * std::cos(a), 0.21 * std::sin(a), -0.43);
  }
  log.mag_units = MagUnits::kGauss;
  return log;
}

}  // namespace plumb::io::dataflash_test
