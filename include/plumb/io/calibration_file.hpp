#pragma once
/// @file
/// The calibration file, `format: plumb-calibration/1` (YAML). One block per sensor, each
/// with the units of the raw readings its parameters apply to, the parameters, and
/// optionally the fit that produced them and 1-sigma uncertainties:
///
///     format: plumb-calibration/1
///     accelerometer:
///       model: linear
///       input_units: counts        # units of the raw readings the parameters apply to
///       output_units: m/s^2
///       bias: [bx, by, bz]         # input units
///       scale: [sx, sy, sz]        # S
///       nonorthogonality: [t_yx, t_zx, t_zy]   # T below the diagonal
///       matrix: [[..],[..],[..]]   # T·S: calibrated = matrix (raw - bias)
///       sigma: {bias: [..], scale: [..], nonorthogonality: [..]}
///       fit: {poses: 38, rmse_before: .., rmse_after: .., units: m/s^2}
///
/// An extended model (`model: quadratic | asymmetric | temperature`, see accel_model.hpp)
/// adds its terms, and its sigma the same keys:
///
///       quadratic: [q_x, q_y, q_z]             # 1/output unit
///       asymmetry: [a_x, a_y, a_z]             # scale s(1+a) above zero, s(1-a) below
///       asymmetry_width: 0.02                  # output units (0.02 g)
///       reference_temperature: 31.2            # degC
///       bias_temperature: [..]                 # input units per K
///       scale_temperature: [..]                # 1/K
///
/// Files are written atomically (a temporary file renamed into place), never over an input.

#include <optional>
#include <string>
#include <vector>

#include "plumb/io/atomic_file.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::io {

inline constexpr const char* kCalibrationFormat = "plumb-calibration/1";

/// The file's text.
std::string to_yaml(const models::ImuCalibration& file);
/// Parses a calibration file's text; `source` names it in errors. Throws InputError naming
/// the key that is missing, unknown or malformed.
models::ImuCalibration parse_calibration(const std::string& text, const std::string& source);
/// Reads and parses a calibration file.
models::ImuCalibration read_calibration(const std::string& path);

/// Writes `calibration` to `path` as YAML, atomically (atomic_file.hpp); refuses to write over
/// any of `inputs`.
void write_calibration(const models::ImuCalibration& calibration, const std::string& path,
                       const std::vector<std::string>& inputs = {});

}  // namespace plumb::io
