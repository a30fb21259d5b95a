#include "plumb/core/units.hpp"

#include <algorithm>
#include <cctype>

#include "plumb/core/error.hpp"

namespace plumb {
namespace {

// Lower-case and drop the characters people vary in unit names: "m/s^2" == "M/S2" == "mps2".
std::string squash(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '/' || c == '^' || c == ' ' || c == '_' || c == '*' || c == '.') continue;
    out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

}  // namespace

double seconds_per(TimeUnits u) {
  switch (u) {
    case TimeUnits::kSeconds:
      return 1.0;
    case TimeUnits::kMilliseconds:
      return 1e-3;
    case TimeUnits::kMicroseconds:
      return 1e-6;
    case TimeUnits::kNanoseconds:
      return 1e-9;
  }
  return 1.0;
}

std::string_view to_string(TimeUnits u) {
  switch (u) {
    case TimeUnits::kSeconds:
      return "s";
    case TimeUnits::kMilliseconds:
      return "ms";
    case TimeUnits::kMicroseconds:
      return "us";
    case TimeUnits::kNanoseconds:
      return "ns";
  }
  return "?";
}
std::string_view to_string(AccelUnits u) {
  switch (u) {
    case AccelUnits::kG:
      return "g";
    case AccelUnits::kMetersPerSecond2:
      return "m/s^2";
    case AccelUnits::kCounts:
      return "counts";
  }
  return "?";
}
std::string_view to_string(GyroUnits u) {
  switch (u) {
    case GyroUnits::kRadPerSecond:
      return "rad/s";
    case GyroUnits::kDegPerSecond:
      return "deg/s";
    case GyroUnits::kCounts:
      return "counts";
  }
  return "?";
}
std::string_view to_string(MagUnits u) {
  switch (u) {
    case MagUnits::kGauss:
      return "gauss";
    case MagUnits::kMicroTesla:
      return "uT";
    case MagUnits::kNanoTesla:
      return "nT";
    case MagUnits::kCounts:
      return "counts";
    case MagUnits::kArbitrary:
      return "arbitrary";
  }
  return "?";
}

std::optional<TimeUnits> parse_time_units(std::string_view s) {
  const std::string q = squash(s);
  if (q == "s" || q == "sec" || q == "seconds") return TimeUnits::kSeconds;
  if (q == "ms" || q == "msec" || q == "milliseconds") return TimeUnits::kMilliseconds;
  if (q == "us" || q == "usec" || q == "microseconds") return TimeUnits::kMicroseconds;
  if (q == "ns" || q == "nsec" || q == "nanoseconds") return TimeUnits::kNanoseconds;
  return std::nullopt;
}
std::optional<AccelUnits> parse_accel_units(std::string_view s) {
  const std::string q = squash(s);
  if (q == "g" || q == "gee") return AccelUnits::kG;
  if (q == "ms2" || q == "mps2" || q == "mss" || q == "ms-2") return AccelUnits::kMetersPerSecond2;
  if (q == "counts" || q == "count" || q == "lsb" || q == "raw" || q == "adc")
    return AccelUnits::kCounts;
  return std::nullopt;
}
std::optional<GyroUnits> parse_gyro_units(std::string_view s) {
  const std::string q = squash(s);
  if (q == "rads" || q == "radpers" || q == "rad") return GyroUnits::kRadPerSecond;
  if (q == "degs" || q == "dps" || q == "degpers" || q == "deg") return GyroUnits::kDegPerSecond;
  if (q == "counts" || q == "count" || q == "lsb" || q == "raw" || q == "adc")
    return GyroUnits::kCounts;
  return std::nullopt;
}
std::optional<MagUnits> parse_mag_units(std::string_view s) {
  const std::string q = squash(s);
  if (q == "gauss" || q == "ga") return MagUnits::kGauss;
  if (q == "ut" || q == "microtesla") return MagUnits::kMicroTesla;
  if (q == "nt" || q == "nanotesla") return MagUnits::kNanoTesla;
  if (q == "counts" || q == "count" || q == "lsb" || q == "raw" || q == "adc")
    return MagUnits::kCounts;
  if (q == "arbitrary" || q == "au" || q == "unit" || q == "1") return MagUnits::kArbitrary;
  return std::nullopt;
}

double accel_factor(AccelUnits from, AccelUnits to) {
  PLUMB_ENSURE(from != AccelUnits::kCounts && to != AccelUnits::kCounts,
               "accel_factor needs physical units");
  if (from == to) return 1.0;
  return from == AccelUnits::kG ? kStandardGravity : 1.0 / kStandardGravity;
}
double gyro_factor(GyroUnits from, GyroUnits to) {
  PLUMB_ENSURE(from != GyroUnits::kCounts && to != GyroUnits::kCounts,
               "gyro_factor needs physical units");
  if (from == to) return 1.0;
  return from == GyroUnits::kDegPerSecond ? 1.0 / kDegPerRad : kDegPerRad;
}

}  // namespace plumb
