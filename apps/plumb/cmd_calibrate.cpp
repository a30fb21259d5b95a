// plumb calibrate: every sensor of one log, through calib::calibrate (the library's pipeline).
// This file turns flags into CalibrationOptions, prints the result and writes the files.

#include <fmt/format.h>

#include <memory>

#include "calibrate_mag.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/error.hpp"
#include "plumb/history/store.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "registry_flags.hpp"
#include "report_output.hpp"

namespace plumb::cli {
namespace {

struct CalibrateArgs {
  LogArgs log;
  /// The registry's options (plumb/options/option_registry.hpp), shared with Python.
  options::CalibrateSettings settings;
  // Only the CLI has these: the files it writes, the comparison it prints, the JSON summary.
  std::string output;
  std::string compare;
  bool json = false;  // the summary as JSON on stdout (run_summary.hpp), no text
  ReportOutput report;
  // The calibration store the session is added to (plumb/history/store.hpp).
  std::string store, device;
  bool keep_refused = false;
};

// The settings as the pipeline takes them, the accelerometer of --accel-from loaded.
calib::CalibrationOptions options_of(const CalibrateArgs& args) {
  calib::CalibrationOptions o = options::resolved(args.settings);
  const std::string& from = args.settings.accel_from;
  if (!from.empty()) {
    const auto given = load_calibration_spec(from, nullptr);
    if (!given.accelerometer) throw InputError(fmt::format("{}: no accelerometer block", from));
    o.accel_model_given = given.accelerometer->model;
  }
  return o;
}

// The store, opened (and checked) before the calibration runs, so a store that cannot take
// the session refuses before any work.
std::optional<history::Store> open_store(const CalibrateArgs& args) {
  if (args.store.empty()) return std::nullopt;
  return history::Store(args.store, history::Store::Access::kReadWrite);
}

// Runs the calibration; a refusal is kept in the store, with its reason, when asked.
calib::CalibrationResult calibrate_or_keep_refusal(const CalibrateArgs& args, const io::ImuLog& log,
                                                   std::optional<history::Store>& store) {
  try {
    return calib::calibrate(log, options_of(args));
  } catch (const DataError& e) {
    if (store && args.keep_refused) {
      const auto id =
          store->add_refused(history::recording_of(log, args.log.inputs(), args.device), e.what());
      note(args.settings.summary.quiet,
           fmt::format("kept the refusal in {} as session {} of {}", args.store, id, args.device));
    }
    throw;
  }
}

void fill_summary(RunSummary& summary, const io::ImuLog& log) {
  summary.log = log.source;
  summary.samples = log.size();
  summary.rate_hz = log.rate_hz;
  summary.duration_s = log.duration_s();
  summary.imu_source = log.imu_source;
  summary.mag_source = log.mag_source;
  summary.warnings = log.warnings;
}

void fill_summary(RunSummary& summary, const calib::CalibrationResult& r) {
  for (auto& w : messages(r.diagnostics, Severity::kWarning))
    summary.warnings.push_back(std::move(w));
  summary.diagnostics = r.diagnostics;
  summary.calibration = r.calibration;
  if (r.accel && r.accel->model_choice)
    summary.accel_model_choice = report::model_choice_rows(*r.accel->model_choice);
  if (r.gyro && r.gyro->model_choice)
    summary.gyro_model_choice = report::model_choice_rows(*r.gyro->model_choice);
}

void run(const CalibrateArgs& args, RunSummary& summary) {
  const bool quiet = args.settings.summary.quiet;
  const bool no_accel = !args.settings.calib.calibrate_accel;
  std::vector<std::string> inputs = args.log.inputs();
  for (const auto* spec : {&args.compare, &args.settings.accel_from})
    if (!spec->empty())
      for (auto& p : calibration_spec_paths(*spec)) inputs.push_back(std::move(p));
  std::vector<io::OutputPath> outputs;
  if (!args.output.empty()) outputs.push_back({"the calibration", args.output});
  if (args.report.wanted()) outputs.push_back({"the report", args.report.path()});
  if (!args.store.empty()) outputs.push_back({"the calibration store", args.store});
  check_files(inputs, outputs);
  auto store = open_store(args);
  auto report_file = args.report.open(inputs);
  const io::ImuLog log = args.log.read_log();
  fill_summary(summary, log);
  for (const auto& d : log.decisions) note(quiet, "read: " + d);
  for (const auto& w : log.warnings) note(quiet, "warning: " + w);
  if (no_accel && (!log.has_mag() || !args.settings.calib.calibrate_mag))
    throw InputError(fmt::format(
        "{}: --no-accel leaves nothing to calibrate ({})", log.source,
        log.has_mag() ? "--no-mag skips the magnetometer" : "the log has no magnetometer columns"));

  const calib::CalibrationResult r = calibrate_or_keep_refusal(args, log, store);
  for (const auto& n : messages(r.diagnostics, Severity::kNote)) note(quiet, n);
  if (!args.json) {
    report::SummaryOptions so = args.settings.summary;
    so.accel_given_by = args.settings.accel_from;
    fmt::print("plumb {} calibrate\n{}", PLUMB_VERSION, report::calibration_summary(log, r, so));
  }
  for (const auto& w : messages(r.diagnostics, Severity::kWarning)) note(quiet, "warning: " + w);
  fill_summary(summary, r);

  if (!args.output.empty()) {
    io::write_calibration(r.calibration, args.output, inputs);
    summary.written.push_back(args.output);
    note(quiet, fmt::format("wrote {}", args.output));
  }
  if (store) {
    const auto id = store->add(r, history::recording_of(log, args.log.inputs(), args.device));
    summary.written.push_back(args.store);
    note(quiet, fmt::format("added session {} of {} to {}", id, args.device, args.store));
  }
  if (report_file) {
    report::ReportOptions ro;
    ro.command = command_line();
    args.report.write(std::move(report_file), report::calibration_report(log, r, ro), quiet);
  }
  if (!args.compare.empty() && r.calibration.accelerometer)
    print_comparison(r.calibration, load_calibration_spec(args.compare, &r.calibration), log,
                     "this calibration", args.compare);
}

}  // namespace

void add_calibrate(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* sub = app.add_subcommand(
      "calibrate", "Calibrate the accelerometer (and gyroscope, magnetometer) from one recording");
  args->log.add_to(*sub);
  sub->add_option("-o,--output", args->output, "Write the calibration file (YAML)");  // CLI only
  const auto& reg = options::calibrate_registry();
  for (const char* group : {"accel", "summary", "gyro"})
    add_registry_group(*sub, args->settings, reg, group);
  auto* no_accel = sub->get_option("--no-accel");
  for (const char* flag : {"--accel-from", "--acc-model", "--acc-data"})
    sub->get_option(flag)->excludes(no_accel);
  // CLI only: the JSON summary on stdout, and a comparison table printed beside it.
  auto* json = sub->add_flag("--json", args->json,
                             "Print the summary as JSON on stdout instead of text, also on "
                             "failure (for scripts; see the README)");
  sub->add_option("--compare", args->compare,
                  "Compare with another calibration on this log: plumb YAML, or imu_tk "
                  "ACC.calib[,GYRO.calib] (output units m/s^2 and rad/s)")
      ->excludes(json);
  add_mag_flags(*sub, args->settings);
  // CLI only: the store the session is added to (the library's history::Store::add).
  auto* store = sub->add_option("--store", args->store,
                                "Add the session to this calibration store (SQLite; created "
                                "when absent; see plumb history)");
  sub->add_option("--device", args->device, "The device the session is of (with --store)")
      ->needs(store);
  sub->add_flag("--keep-refused", args->keep_refused,
                "Keep a refused calibration in the store, with its reason (with --store)")
      ->needs(store);
  args->report.add_to(*sub);
  sub->callback([args] {
    if (!args->store.empty() && args->device.empty())
      throw CLI::RequiredError("--device (the device the session is of, with --store)");
    RunSummary summary;
    summary.command = "calibrate";
    run_with_summary(args->json, summary, [&] { run(*args, summary); });
  });
}

}  // namespace plumb::cli
