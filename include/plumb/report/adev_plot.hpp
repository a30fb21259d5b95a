#pragma once
/// @file
/// Outputs of a noise analysis besides Kalibr's file: the Allan deviation curves as CSV, and
/// as a self-contained SVG plot (log-log axes, one panel per sensor, the measured points with
/// their confidence intervals and the fitted model as a line; no scripts, fonts or links).

#include <string>

#include "plumb/noise/noise_analysis.hpp"

namespace plumb::report {

/// One row per averaging time: `tau_s`, then per axis its deviation, interval, independent
/// averages and the fitted model, SI units named in the header.
std::string adev_csv(const noise::NoiseAnalysis& analysis);

/// The SVG document.
std::string adev_svg(const noise::NoiseAnalysis& analysis, const std::string& title);

}  // namespace plumb::report
