#pragma once
// plumb calibrate, the magnetometer's flags: the registry's "mag" group
// (plumb/options/option_registry.hpp), bound to the calibrate settings (the fit itself is
// calib::calibrate's, plumb/calib/mag_calibrator.hpp).

#include <CLI/CLI.hpp>

#include "plumb/options/option_registry.hpp"

namespace plumb::cli {

/// Adds --field-norm, --mag-robust, --mag-robust-threshold, --mag-align-tolerance,
/// --mag-no-align and --no-mag to `app`, bound to `settings`.
void add_mag_flags(CLI::App& app, options::CalibrateSettings& settings);

}  // namespace plumb::cli
