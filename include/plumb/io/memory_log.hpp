#pragma once
/// @file
/// Logs that live in memory only: assembled from arrays by a front end (the Python module's
/// `plumb.Log(t=..., acc=...)`), and corrected by a calibration without a file on either side
/// (the in-memory counterpart of apply_calibration in corrected_log.hpp, which streams files).

#include <optional>

#include "plumb/io/imu_log.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::io {

/// Completes a log whose samples were filled in directly: timestamps from `rate_hz` [Hz] when
/// t_s is empty (0 samples apart from the rate: t = i / rate), then ImuLog::rate_hz from the
/// timestamps. Throws InputError (naming `log.source` and the sample) when the sensors'
/// lengths differ from the timestamps', a timestamp is not finite or not after the one before,
/// a reading is not finite, or there is no sample at all.
void finish_log(ImuLog& log, std::optional<double> rate_hz = std::nullopt);

/// The log with every sensor the calibration has a block for corrected through its model
/// (accelerometer and gyroscope in their output units, the magnetometer in field_norm units),
/// everything else (time, temperature, sensors without a block) as it was. The same models
/// and the same checks as apply_calibration: InputError when the log's units differ from the
/// calibration's input units, when a temperature model meets a log without temperature, a
/// g-sensitive gyroscope a log or calibration without an accelerometer, or when the
/// calibration has no sensor the log holds.
ImuLog apply_calibration(const models::ImuCalibration& calibration, const ImuLog& log);

}  // namespace plumb::io
