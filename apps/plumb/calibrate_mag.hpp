#pragma once
// plumb calibrate, the magnetometer's flags: they bind to the calibration options (the fit
// itself is calib::calibrate's, plumb/calib/mag_calibrator.hpp).

#include <CLI/CLI.hpp>

#include "plumb/calib/pipeline.hpp"

namespace plumb::cli {

/// Adds --field-norm, --mag-robust, --mag-robust-threshold, --mag-align-tolerance,
/// --mag-no-align and --no-mag to `app`, bound to `options`.
void add_mag_flags(CLI::App& app, calib::CalibrationOptions& options);

}  // namespace plumb::cli
