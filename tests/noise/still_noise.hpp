#pragma once
// A simulated still record's six axes through the Allan analysis in process (no text), as
// analyze_still_log does after reading.

#include <gtest/gtest.h>

#include <vector>

#include "plumb/noise/allan.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/sim/still_simulator.hpp"

namespace plumb::test {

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
