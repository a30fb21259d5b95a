#pragma once
// Command-line pieces shared by the subcommands: the log-reading flags, and printing.

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "run_summary.hpp"

namespace plumb::cli {

/// Flags that say how to read a log, as every subcommand that reads one accepts them.
struct LogArgs {
  std::string log;               // positional: one file with every column
  std::string accel, gyro, mag;  // or one file per sensor
  std::string columns;
  double rate_hz = 0;
  std::string time_units, acc_units, gyro_units, mag_units;
  bool skip_bad_rows = false;

  void add_to(CLI::App& app, bool positional_required = false);
  /// The reader options the flags give (--columns, --rate, --time-units, --skip-bad-rows).
  [[nodiscard]] io::ReadOptions read_options() const;
  /// Reads the log the flags name; throws InputError or CLI::ValidationError.
  [[nodiscard]] io::ImuLog read() const;
  /// The input files, so outputs never overwrite them.
  [[nodiscard]] std::vector<std::string> inputs() const;
};

/// A calibration named on the command line: a plumb YAML file, an imu_tk accelerometer
/// `.calib`, or `ACC.calib,GYRO.calib`. imu_tk files carry no units: the input units are
/// `other`'s (counts without one), the output units as given.
io::CalibrationFile load_calibration_spec(const std::string& spec, const io::CalibrationFile* other,
                                          const std::string& imu_tk_accel_out = "m/s^2",
                                          const std::string& imu_tk_gyro_out = "rad/s");
/// Prints the parameters of `a` and `b` side by side and their residuals on `log`.
void print_comparison(const io::CalibrationFile& a, const io::CalibrationFile& b,
                      const io::ImuLog& log, const std::string& name_a, const std::string& name_b);

/// Runs a subcommand's body; with `json` prints `summary` as JSON on stdout afterwards, also
/// when the body throws: the error goes into the summary and is rethrown, so main still
/// prints its one line and exits with its code.
void run_with_summary(bool json, RunSummary& summary, const std::function<void()>& body);

/// Prints to stderr unless quiet.
void note(bool quiet, const std::string& line);

/// "x.xxx s" style, e.g. for durations.
std::string seconds(double s);

}  // namespace plumb::cli
