#pragma once
/// @file
/// The rows of a log already in memory (io::ImuLog: read from a file, or assembled from arrays
/// by a front end such as the Python module) as a RowSource, so the streamed stages (the noise
/// analysis) take it the same way as a file: the same checks, the same decisions.

#include <memory>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"

namespace plumb::io {

/// The rows of `log`: time [s], then the accelerometer, gyroscope and temperature columns it
/// has (named t, ax, ay, az, gx, gy, gz, temp), the units of ImuLog::accel_units and
/// gyro_units as the columns' unit hints; Row::line counts samples from 1. The magnetometer
/// (its own time base) is left out. `log` must outlive the source.
std::unique_ptr<RowSource> rows_of(const ImuLog& log);

}  // namespace plumb::io
