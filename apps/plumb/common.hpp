#pragma once
// Command-line pieces shared by the subcommands: the log-reading flags, option helpers, and
// printing.

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plumb/detect/poses.hpp"
#include "plumb/io/file_plan.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/models/imu_calibration.hpp"
#include "run_summary.hpp"

namespace plumb::cli {

/// Validators for numeric options with a message a user reads ("must be positive, not 0")
/// instead of CLI11's range in full double precision.
const CLI::Validator& positive();
const CLI::Validator& non_negative();

/// For output flags: an empty path is refused ("-o ''" would write nothing and exit 0).
const CLI::Validator& output_path();

/// Puts output_path() on every subcommand's output flags (--output, --report, --csv, --plot,
/// --truth, --update-calibration), so no subcommand forgets one.
void guard_output_flags(CLI::App& app);

/// Before any work: refuses an output that is an input or another output (io::check_file_plan),
/// and tells a user at a terminal which FIFO among `inputs` it is waiting on.
void check_files(const std::vector<std::string>& inputs,
                 const std::vector<io::OutputPath>& outputs);

/// The files a calibration spec names (`A.calib,G.calib` is two).
std::vector<std::string> calibration_spec_paths(const std::string& spec);

/// --columns, --time-units and (with `with_rate`) --rate, bound to `read` (the registry's
/// "layout" group, plumb/options/option_registry.hpp).
void add_layout_flags(CLI::App& app, io::ReadOptions& read, bool with_rate);

/// --topic, --mag-topic, --temp-topic and --time (bags), bound to `read` (group "bag").
void add_bag_flags(CLI::App& app, io::ReadOptions& read);

/// The still detection's flags of `plumb inspect` and `plumb view` (--threshold, --window,
/// --min-pose, --min-still-start).
void add_detection_flags(CLI::App& app, detect::PoseDetectionOptions& d);

/// Flags that say how to read a log, as every subcommand that reads one accepts them; they
/// bind to `read`, whose defaults are the library's.
struct LogArgs {
  std::string log;       // positional: one file with every column
  io::SplitPaths split;  // or one file per sensor
  io::ReadOptions read;

  void add_to(CLI::App& app, bool positional_required = false);
  [[nodiscard]] bool is_split() const {
    return !split.accel.empty() || !split.gyro.empty() || !split.mag.empty();
  }
  /// Throws CLI::ValidationError unless exactly one of LOG and the per-sensor files is given.
  void check_one_source() const;
  /// Reads the log the flags name; throws InputError or CLI::ValidationError.
  [[nodiscard]] io::ImuLog read_log() const;
  /// The input files, so outputs never overwrite them.
  [[nodiscard]] std::vector<std::string> inputs() const;
};

/// `--name CHOICE` from a fixed list of (name, value) into `field`, the current value shown
/// as the default.
template <typename Field, typename Value>
CLI::Option* add_choice(CLI::App& app, const std::string& name, Field& field,
                        std::vector<std::pair<std::string, Value>> choices,
                        const std::string& description) {
  std::vector<std::string> names;
  std::string current;
  for (const auto& [k, v] : choices) {
    names.push_back(k);
    if constexpr (std::is_same_v<Field, Value>)
      if (current.empty() && v == field) current = k;
  }
  auto* opt = app.add_option_function<std::string>(
      name,
      [&field, choices](const std::string& s) {
        for (const auto& [k, v] : choices)
          if (k == s) field = v;
      },
      description);
  opt->check(CLI::IsMember(names));
  if (!current.empty()) opt->default_str(current);
  return opt;
}

/// A calibration named on the command line: a plumb YAML file, an imu_tk accelerometer
/// `.calib`, or `ACC.calib,GYRO.calib`. imu_tk files carry no units: the input units are
/// `other`'s (counts without one), the output units as given.
models::ImuCalibration load_calibration_spec(const std::string& spec,
                                             const models::ImuCalibration* other,
                                             const std::string& imu_tk_accel_out = "m/s^2",
                                             const std::string& imu_tk_gyro_out = "rad/s");
/// Prints the parameters of `a` and `b` side by side and their residuals on `log`.
void print_comparison(const models::ImuCalibration& a, const models::ImuCalibration& b,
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
