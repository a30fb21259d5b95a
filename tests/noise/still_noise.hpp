#pragma once
// A simulated still record's six axes through the Allan analysis in process (no text), as
// analyze_still_log does after reading.

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "plumb/noise/allan.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/sim/still_simulator.hpp"

namespace plumb::test {

// One hour at 100 Hz with one axis of each sensor clearly the noisiest, the random walks large
// enough to be seen well below the longest averaging time (a tenth of the record, 360 s): the
// white noise and the walk cross at 3N²/K² = 75 s (gyroscope) and 19 s (accelerometer).
inline sim::StillOptions hour_at_100hz(std::uint64_t seed) {
  sim::StillOptions o;
  o.seed = seed;
  o.rate_hz = 100;
  o.duration_s = 3600;
  o.accel_noise_density << 2e-3, 0.7e-3, 0.7e-3;  // m/s^2/sqrt(Hz)
  o.accel_bias_walk << 8e-4, 3e-4, 3e-4;          // m/s^3/sqrt(Hz)
  o.gyro_noise_density << 2e-4, 0.7e-4, 0.7e-4;   // rad/s/sqrt(Hz)
  o.gyro_bias_walk << 4e-5, 1.5e-5, 1.5e-5;       // rad/s^2/sqrt(Hz)
  return o;
}

inline std::vector<noise::AxisNoise> analyze_still(const sim::StillOptions& o) {
  sim::StillSimulator sim(o);
  noise::AllanAccumulator acc(6);
  sim::StillSample s;
  double v[6];
  while (sim.next(s)) {
    for (int i = 0; i < 3; ++i) {
      v[i] = s.accel[i];
      v[3 + i] = s.gyro[i];
    }
    acc.add(v);
  }
  EXPECT_EQ(acc.size(), static_cast<std::size_t>(o.duration_s * o.rate_hz));
  return noise::analyze_channels(acc, o.rate_hz,
                                 {"accel x", "accel y", "accel z", "gyro x", "gyro y", "gyro z"},
                                 {false, false, false, true, true, true});
}

}  // namespace plumb::test
