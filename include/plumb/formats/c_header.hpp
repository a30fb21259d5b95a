#pragma once
/// @file
/// The correction as a self-contained C99 header for firmware: one `static inline` function
/// per sensor in the calibration file, in the seed's expanded form with the bias folded into
/// the offset,
///
///     out[0] = 1.0064f*raw[0] - 0.0009f;              (ACC_fx = 1.0064*acc_nx - 0.0009)
///     out[1] = -0.0157f*raw[0] + 0.9969f*raw[1] + 0.0052f;
///
/// i.e. out = A·raw + c with A = T·S, c = −T·S·b (accelerometer), A = M, c = −M·b
/// (gyroscope), A = matrix, c = −matrix·offset (magnetometer). The functions map raw readings
/// (the calibration's input units) to calibrated ones (its output units), never the other way.
///
/// The header compiles warning-free with `-std=c99 -Wall -Wextra -Werror -pedantic` as C and
/// with `-std=c++11 ...` as C++ (include guard, `extern "C"`, constants as macros so an unused
/// one costs nothing).

#include <string>

#include "plumb/io/calibration_file.hpp"

namespace plumb::formats {

/// The C type the generated functions compute in.
enum class CType {
  kFloat,   ///< `float`, constants printed with 9 significant digits and an `f` suffix
  kDouble,  ///< `double`, constants printed with 17 significant digits
};

/// The header's text for every sensor block in `file`. `prefix` (a C identifier, default
/// "plumb") starts every function name (`plumb_accel_correct`), macro (`PLUMB_ACCEL_A00`) and
/// the include guard; `source` names the calibration in the header's comment. Throws
/// InputError for a prefix that is not a C identifier or a parameter that is not finite.
std::string c_header(const models::ImuCalibration& file, CType type,
                     const std::string& prefix = "plumb", const std::string& source = "");

/// The C literal of `v` in `type`: `1.0064f`, `-1e-05f`, `1.0f` (float, `%.9g`), or
/// `1.0064` (double, `%.17g`); a literal that reads back as the nearest `type` value.
std::string c_literal(double v, CType type);

}  // namespace plumb::formats
