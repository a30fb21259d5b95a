#pragma once
/// @file
/// Units of the raw and calibrated readings, and their names as written in files and flags.
///
/// Convention used across plumb: a `*_raw` vector is a reading as it stands in the log, in
/// the sensor's input units (possibly ADC counts); the same name without `_raw` is on the
/// calibrated side of a model, in the output units.

#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace plumb {

/// Standard gravity [m/s^2] (CGPM 1901), the default |g| when the output is in m/s^2.
inline constexpr double kStandardGravity = 9.80665;
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;
/// "No temperature measured": what a model's temperature argument is given when the log has
/// no temperature column. A temperature model is then evaluated at its reference temperature.
inline constexpr double kNoTemperature = std::numeric_limits<double>::quiet_NaN();

enum class TimeUnits { kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };
enum class AccelUnits { kG, kMetersPerSecond2, kCounts };
enum class GyroUnits { kRadPerSecond, kDegPerSecond, kCounts };
enum class MagUnits { kGauss, kMicroTesla, kNanoTesla, kCounts, kArbitrary };

/// Seconds per one unit of `u` (1e-3 for milliseconds).
double seconds_per(TimeUnits u);

std::string_view to_string(TimeUnits u);
std::string_view to_string(AccelUnits u);
std::string_view to_string(GyroUnits u);
std::string_view to_string(MagUnits u);

/// Parse a unit name as users write it ("m/s^2", "m/s2", "mps2", "g", "counts", "lsb", ...);
/// std::nullopt when the name is not known.
std::optional<TimeUnits> parse_time_units(std::string_view s);
std::optional<AccelUnits> parse_accel_units(std::string_view s);
std::optional<GyroUnits> parse_gyro_units(std::string_view s);
std::optional<MagUnits> parse_mag_units(std::string_view s);

/// Multiplier that takes an acceleration from `from` to `to` (both physical: g or m/s^2).
double accel_factor(AccelUnits from, AccelUnits to);
/// Multiplier that takes an angular rate from `from` to `to` (both physical).
double gyro_factor(GyroUnits from, GyroUnits to);

}  // namespace plumb
