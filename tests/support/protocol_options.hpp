#pragma once
// The protocol recording most tests simulate: physical units (g, rad/s), percent-level
// accelerometer errors and a full gyroscope matrix, no noise unless a test adds it.

#include <cstdint>

#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::test {

// The seed's accelerometer errors (in g): what a sensor that needs calibrating has. A test of
// something else (the gyroscope, a plan) gives its simulated accelerometer these, since an
// accelerometer without errors has nothing to calibrate and is refused (never worse than raw).
inline void add_seed_accel_errors(models::AccelModel& m) {
  m.scale << 1.0064, 0.9969, 0.9937;
  m.bias << 0.0009, -0.0052, 0.0136;
  m.nonorthogonality << -0.0156, 0.0531, 0.0034;
}

inline sim::ProtocolOptions physical_protocol(double rate_hz, int poses, std::uint64_t seed = 21) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.rate_hz = rate_hz;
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
  return o;
}

// The CLI's simulated part in SI units as an autopilot logs it (float m/s² and rad/s, 200 Hz,
// 24 shuffled poses), warming from 22 to 34 degC.
inline sim::ProtocolOptions autopilot_si_protocol(std::uint64_t seed) {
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
  return o;
}

}  // namespace plumb::test
