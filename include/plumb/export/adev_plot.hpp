#pragma once
/// @file
/// Outputs of a noise analysis besides Kalibr's file: the Allan deviation curves as CSV, and
/// as a self-contained SVG plot (log-log axes, one panel per sensor, the measured points with
/// their confidence intervals and the fitted model as a line; no scripts, fonts or links).

#include <string>

#include "plumb/calib/noise_analysis.hpp"

namespace plumb::exporters {

/// One row per averaging time: `tau_s`, then per axis its deviation, interval, independent
/// averages and the fitted model, SI units named in the header.
std::string adev_csv(const calib::NoiseAnalysis& analysis);

/// The SVG document.
std::string adev_svg(const calib::NoiseAnalysis& analysis, const std::string& title);

}  // namespace plumb::exporters
