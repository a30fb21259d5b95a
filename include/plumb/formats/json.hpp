#pragma once
/// @file
/// The calibration file as JSON: the same keys and nesting as the YAML file
/// (`format`, `generator`, `accelerometer{...}`, `gyroscope{...}`, `magnetometer{...}`, see
/// calibration_file.hpp), every number at full double precision (the shortest text that reads
/// back bit for bit), vectors as arrays and matrices as arrays of rows. A number that is not finite
/// is written as `null` (JSON has no NaN).

#include <string>

#include "plumb/io/calibration_file.hpp"

namespace plumb::formats {

/// The JSON text (an object, two-space indented, ending in a newline).
std::string to_json(const models::ImuCalibration& file);

}  // namespace plumb::formats
