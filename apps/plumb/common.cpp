#include "common.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "plumb/core/error.hpp"
#include "registry_flags.hpp"

namespace plumb::cli {

namespace {

CLI::Validator number_check(bool (*ok)(double), const char* what, const char* name) {
  return CLI::Validator(
      [ok, what](std::string& s) -> std::string {
        double v = 0;
        if (!io::parse_double(s, v)) return "expected a number, not '" + s + "'";
        return ok(v) ? std::string() : std::string("must be ") + what + ", not " + s;
      },
      name);
}

}  // namespace

const CLI::Validator& positive() {
  static const CLI::Validator v = number_check([](double x) { return x > 0; }, "positive", "> 0");
  return v;
}

const CLI::Validator& non_negative() {
  static const CLI::Validator v =
      number_check([](double x) { return x >= 0; }, "zero or more", ">= 0");
  return v;
}

const CLI::Validator& output_path() {
  static const CLI::Validator v(
      [](std::string& s) { return s.empty() ? std::string("an empty path; name a file") : ""; },
      "PATH");
  return v;
}

void guard_output_flags(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    for (CLI::Option* opt : sub->get_options())
      for (const char* name :
           {"--output", "--report", "--csv", "--plot", "--truth", "--update-calibration"})
        if (opt->check_name(name)) opt->check(output_path());
}

void check_files(const std::vector<std::string>& inputs,
                 const std::vector<io::OutputPath>& outputs) {
  io::check_file_plan(inputs, outputs);
  if (::isatty(STDERR_FILENO) == 0) return;
  for (const auto& in : inputs) {
    struct stat st {};
    if (!in.empty() && in != io::kStdStream && ::stat(in.c_str(), &st) == 0 && S_ISFIFO(st.st_mode))
      std::fprintf(stderr, "plumb: %s is a FIFO: waiting for a program to write to it\n",
                   in.c_str());
  }
}

std::vector<std::string> calibration_spec_paths(const std::string& spec) {
  std::vector<std::string> paths;
  std::size_t from = 0;
  for (std::size_t comma; (comma = spec.find(',', from)) != std::string::npos; from = comma + 1)
    paths.push_back(spec.substr(from, comma - from));
  paths.push_back(spec.substr(from));
  return paths;
}

void add_layout_flags(CLI::App& app, io::ReadOptions& read, bool with_rate) {
  const auto& reg = options::read_registry();
  if (with_rate)
    add_registry_group(app, read, reg, "layout");
  else
    add_registry_group(app, read, reg, "layout", {"rate"});
}

void add_bag_flags(CLI::App& app, io::ReadOptions& read) {
  add_registry_group(app, read, options::read_registry(), "bag");
}

void LogArgs::add_to(CLI::App& app, bool positional_required) {
  // The positional log is the CLI's own (Python's read_log takes it as its first argument).
  auto* opt = app.add_option(
      "log", log,
      "Log with all columns (CSV or whitespace text), or a bag: ROS 1 .bag, MCAP, ROS 2 bag "
      "folder or .db3");
  if (positional_required) opt->required();
  add_registry_group(app, split, options::split_registry(), "split");
  add_layout_flags(app, read, true);
  add_registry_group(app, read, options::read_registry(), "units");
  add_bag_flags(app, read);
}

void LogArgs::check_one_source() const {
  if (is_split() && !log.empty())
    throw CLI::ValidationError("LOG", "give either LOG or --accel/--gyro/--mag files, not both");
  if (!is_split() && log.empty()) throw CLI::ValidationError("LOG", "no log given");
}

io::ImuLog LogArgs::read_log() const {
  check_one_source();
  return is_split() ? io::read_split_logs(split, read) : io::read_log(log, read);
}

std::vector<std::string> LogArgs::inputs() const {
  return {log, split.accel, split.gyro, split.mag};
}

void run_with_summary(bool json, RunSummary& summary, const std::function<void()>& body) {
  if (!json) return body();
  auto failed = [&](ExitCode code, const char* what) {
    summary.exit_code = code;
    summary.error = what;
    summary.calibration.reset();  // nothing was fitted that may be used
    summary.noise.reset();
    fmt::print("{}", summary_json(summary));
    std::fflush(stdout);
  };
  try {
    body();
  } catch (const Error& e) {
    failed(exit_code_of(e), message_of(e).c_str());
    throw;
  } catch (const CLI::Error& e) {
    failed(ExitCode::kUsage, e.what());
    throw;
  } catch (const std::exception& e) {
    failed(ExitCode::kInternal, e.what());
    throw;
  }
  fmt::print("{}", summary_json(summary));
}

void note(bool quiet, const std::string& line) {
  if (quiet) return;
  std::fflush(stdout);  // keep notes in order with the summary on a terminal
  std::fprintf(stderr, "%s\n", line.c_str());
}

std::string seconds(double s) { return fmt::format("{:.1f} s", s); }

void add_detection_flags(CLI::App& app, detect::PoseDetectionOptions& d) {
  app.add_option("--threshold", d.threshold_factor, "Still threshold, x the still start's variance")
      ->capture_default_str()
      ->check(positive());
  app.add_option("--window", d.detector.window_s, "Variance window [s]")
      ->capture_default_str()
      ->check(positive());
  app.add_option("--min-pose", d.detector.min_pose_s, "Shortest still pose kept [s]")
      ->capture_default_str()
      ->check(positive());
  app.add_option("--min-still-start", d.detector.min_still_start_s, "Shortest still start [s]")
      ->capture_default_str()
      ->check(positive());
}

}  // namespace plumb::cli
