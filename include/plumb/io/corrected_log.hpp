#pragma once
/// @file
/// `plumb apply`: a log with its accelerometer, gyroscope and magnetometer columns run
/// through a calibration, every other column (time, temperature, labels) copied as it was.
/// Streams: memory stays constant whatever the log's size.
///
/// Calibrated columns keep their names with the output units appended (`ax` -> `ax_g`,
/// `gyr_x` -> `gyr_x_rads`), so tools that read the raw log read the corrected one, and
/// plumb reads the units back from the names. Magnetometer columns keep their names (their
/// unit is the calibration's field_norm).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "plumb/io/calibration_file.hpp"
#include "plumb/io/log_reader.hpp"

namespace plumb::io {

struct ApplyOptions {
  ReadOptions read;
  /// Called now and then with the bytes read and the file's size.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const { return read.IsValid(error); }
};

struct ApplyStats {
  std::uint64_t rows = 0;
  std::uint64_t bytes = 0;
  std::vector<std::string> notes;  ///< which sensors were corrected, which passed through
};

/// Applies `calibration` to the log at `log_path`, writing `out_path` atomically. Throws
/// InputError when the output would overwrite the log, when a column's units (from its
/// name) differ from the calibration's input units, or when the calibration has no sensor
/// the log holds.
ApplyStats apply_calibration(const models::ImuCalibration& calibration, const std::string& log_path,
                             const std::string& out_path, const ApplyOptions& options = {});

/// The suffix written after a calibrated column's name for these units ("g", "mps2",
/// "rads", "dps").
std::string unit_suffix(AccelUnits u);
std::string unit_suffix(GyroUnits u);

}  // namespace plumb::io
