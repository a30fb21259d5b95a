#pragma once
// plumb calibrate, the magnetometer part: its flags, the fit from them, the summary and the
// calibration file block. The algorithms are in plumb/calib/mag_calibrator.hpp.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::cli {

/// Magnetometer flags of `plumb calibrate`.
struct MagArgs {
  double field_norm = 1.0;        // --field-norm: |calibrated field|
  std::string robust = "huber";   // --mag-robust: huber, cauchy or none
  double robust_sigmas = 4.0;     // --mag-robust-threshold: x robust sigma
  double align_tolerance = 0.02;  // --mag-align-tolerance: | |a| - g | / g without still poses
  bool no_align = false;          // --mag-no-align
  bool skip = false;              // --no-mag

  void add_to(CLI::App& app);
};

/// The magnetometer calibration the flags ask for; std::nullopt when the log has no
/// magnetometer (or --no-mag). With `accel_or_null`, aligned to that accelerometer over its
/// still poses. Throws DataError when the data cannot support the fit.
std::optional<calib::MagCalibration> fit_mag_from_args(
    const io::ImuLog& log, const MagArgs& args, const calib::AccelCalibration* accel_or_null);

/// Prints the magnetometer summary to stdout.
void print_mag(const calib::MagCalibration& cal);

/// The calibration file's `magnetometer:` block.
io::MagBlock mag_block(const calib::MagCalibration& cal);

}  // namespace plumb::cli
