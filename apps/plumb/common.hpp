#pragma once
// Command-line pieces shared by the subcommands: the log-reading flags, and printing.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "plumb/io/imu_log.hpp"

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

/// Prints to stderr unless quiet.
void note(bool quiet, const std::string& line);

/// "x.xxx s" style, e.g. for durations.
std::string seconds(double s);

}  // namespace plumb::cli
