#pragma once
/// @file
/// Errors in three tiers (see STYLE.md):
///  - a broken contract inside the library aborts through PLUMB_ENSURE;
///  - bad input (a file that cannot be read as asked, options out of range) throws InputError;
///  - data that cannot support the requested fit throws DataError.
/// Messages speak of the data, never of a front end's flags: where the user can do something
/// about an error, the error carries a Remedy, and each front end (the `plumb` tool, the Python
/// module) says it in its own words ("pass --rate HZ", "rate_hz=..."). Exit codes belong to the
/// tool, not to the library.

#include <stdexcept>
#include <string>
#include <string_view>

namespace plumb {

/// What the user can do about an error, when the library can tell.
enum class Remedy {
  kNone,
  kNameColumns,            ///< say which column holds what (time, ax, ..., temp)
  kNameTimeColumn,         ///< say which column is time, or give a rate
  kGiveRate,               ///< give the sampling rate of a log without timestamps
  kGiveTimeUnits,          ///< say the time column's units
  kGiveTemperature,        ///< name the temperature column
  kGiveAccelScale,         ///< raw accelerometer counts: a calibration or a nominal counts/g
  kGiveGyroScale,          ///< raw gyroscope counts: a calibration or a nominal counts/(deg/s)
  kGiveGyroUnits,          ///< the gyroscope's units cannot be told from the data
  kSplitAtGaps,            ///< cut the log at its timestamp gaps and pool the pieces
  kMagnetometerAlone,      ///< calibrate the magnetometer alone, without the accelerometer
  kUseNineParameterModel,  ///< a format that holds only the 9-parameter accelerometer model
  kUseStdin,               ///< not a serial port: pipe the stream in instead
  kLeaveGyroOut,           ///< calibrate the other sensors without the gyroscope
  kLeaveMagOut,            ///< calibrate the other sensors without the magnetometer
};

/// Base of plumb's own exceptions; what() is one line a user can act on.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, Remedy remedy = Remedy::kNone)
      : std::runtime_error(message), remedy_(remedy) {}
  /// What the user can do about it (Remedy::kNone when nothing in particular).
  [[nodiscard]] Remedy remedy() const { return remedy_; }

 private:
  Remedy remedy_;
};

/// A malformed or inconsistent input: `log.csv:1203: column 'az': not a number: "1.2.3"`;
/// also options out of their range.
class InputError : public Error {
 public:
  using Error::Error;
};

/// Data that cannot support the fit: too few poses, an unexcited axis, no still start.
class DataError : public Error {
 public:
  using Error::Error;
};

/// `e` with its message starting with `source: ` (the file it is about), unless it already
/// does, so a refusal from deep in a fit still names the log. The remedy is kept.
[[nodiscard]] DataError about(const std::string& source, const DataError& e);

/// Throws InputError(`what: why`) unless `options.IsValid(&why)`: how the library refuses
/// options out of range instead of aborting.
template <typename Options>
void require_valid(const Options& options, std::string_view what) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(std::string(what) + ": " + why);
}

[[noreturn]] void ensure_failed(const char* expr, const char* file, int line,
                                const std::string& msg);

}  // namespace plumb

/// Checks a contract inside the library; on failure prints the expression and aborts.
#define PLUMB_ENSURE(expr, msg)                                            \
  do {                                                                     \
    if (!(expr)) ::plumb::ensure_failed(#expr, __FILE__, __LINE__, (msg)); \
  } while (false)
