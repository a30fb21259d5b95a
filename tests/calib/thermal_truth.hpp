#pragma once
// A thermal fit against the warm-up it was simulated from: each axis' correction within 3 of
// its own sigma of the truth at five temperatures across the sweep (the accelerometer's as
// its change from the reference temperature, all the fit determines).

#include <gtest/gtest.h>

#include <cmath>

#include "plumb/calib/thermal_fit.hpp"
#include "plumb/sim/warmup_simulator.hpp"

namespace plumb::test {

inline void expect_thermal_truth(const calib::ThermalCalibration& c, const sim::WarmupOptions& o) {
  ASSERT_TRUE(c.gyro.fitted && c.accel.fitted);
  for (const auto s : {Sensor::kGyro, Sensor::kAccel})
    for (int axis = 0; axis < 3; ++axis)
      for (int i = 0; i < 5; ++i) {
        const double t = c.t_min_c + (c.t_max_c - c.t_min_c) * i / 4;
        const auto& ax = (s == Sensor::kGyro ? c.gyro : c.accel).axes[axis];
        const double truth = s == Sensor::kGyro
                                 ? o.gyro_bias(t)[axis]
                                 : o.accel_bias(t)[axis] - o.accel_bias(c.t_ref_c)[axis];
        EXPECT_LE(std::abs(ax.value_at(t, c.t_ref_c) - truth), 3 * ax.sigma_at(t, c.t_ref_c))
            << to_string(s) << " axis " << axis << " at " << t;
      }
}

}  // namespace plumb::test
