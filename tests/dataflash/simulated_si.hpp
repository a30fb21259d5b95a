#pragma once
// The simulated protocol the DataFlash tests write: the CLI's in SI units, as an ArduPilot
// board logs it, with a warm-up and a slowly turning magnetometer field.

#include <cmath>
#include <cstdint>

#include "plumb/io/imu_log.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "support/protocol_options.hpp"

namespace plumb::io::dataflash_test {

// The CLI's simulated protocol in SI units, as an ArduPilot board logs it, with a warm-up,
// and a magnetometer sample every tenth IMU sample (a field turning slowly, in gauss).
inline ImuLog simulate_si(std::uint64_t seed) {
  ImuLog log = sim::simulate_protocol(test::autopilot_si_protocol(seed)).log;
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
