#pragma once
/// @file
/// A thermal calibration as YAML: the sweep, and per sensor and axis the coefficients of
/// (T − t_ref)^k, their covariance, and the residuals before and after, in SI units.

#include <string>

#include "plumb/calib/thermal_fit.hpp"

namespace plumb::formats {

/// The YAML text of `cal` (numbers at 17 significant digits: read back exactly).
std::string thermal_yaml(const calib::ThermalCalibration& cal);

}  // namespace plumb::formats
