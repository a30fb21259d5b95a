// plumb calibrate: every sensor of one log, through calib::calibrate (the library's pipeline).
// This file turns flags into CalibrationOptions, prints the result and writes the files.

#include <fmt/format.h>

#include <memory>

#include "calibrate_mag.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "report_output.hpp"

namespace plumb::cli {
namespace {

struct CalibrateArgs {
  LogArgs log;
  calib::CalibrationOptions options;
  report::SummaryOptions summary;
  std::string output;
  std::string compare;
  std::string accel_from;
  bool no_accel = false;  // --no-accel: the magnetometer alone, in its own frame
  bool json = false;      // the summary as JSON on stdout (run_summary.hpp), no text
  ReportOutput report;
};

void add_accel_flags(CLI::App& sub, calib::CalibrationOptions& o) {
  auto& a = o.accel;
  add_parsed(
      sub, "--output-units", a.output_units,
      [](const std::string& s) {
        const auto u = parse_accel_units(s);
        return u && *u != AccelUnits::kCounts ? u : std::nullopt;
      },
      "g or m/s^2",
      "Units of the calibrated acceleration: g or m/s^2 (default: input units, g for counts)");
  sub.add_option("--gravity", a.gravity, "|g| in the output units (default 1 g or 9.80665 m/s^2)")
      ->check(positive());
  sub.add_option("--threshold", a.threshold_factor,
                 "Still threshold, x the still start's variance (default: chosen by a sweep)")
      ->check(positive());
  sub.add_option("--window", a.detector.window_s, "Variance window [s]")
      ->capture_default_str()
      ->check(positive());
  sub.add_option("--min-pose", a.detector.min_pose_s, "Shortest still pose kept [s]")
      ->capture_default_str()
      ->check(positive());
  sub.add_option("--min-still-start", a.detector.min_still_start_s, "Shortest still start [s]")
      ->capture_default_str()
      ->check(positive());
  auto* model = sub.add_option_function<std::string>(
      "--acc-model",
      [&a](const std::string& s) {
        a.choose_model = s == "auto";
        if (!a.choose_model) a.fit.model = *models::parse_accel_model_kind(s);
      },
      "Accelerometer model: linear (the 9-parameter model: bias, scale, non-orthogonality, "
      "T*S*(raw - b); 'seed9' is read as linear), "
      "quadratic, asymmetric, temperature (needs a temperature column), or auto (chosen by "
      "leave-one-pose-out cross-validation)");
  model->check(
      CLI::IsMember({"linear", "seed9", "quadratic", "asymmetric", "temperature", "auto"}));
  model->default_str(a.choose_model ? "auto" : std::string(models::to_string(a.fit.model)));
  auto* data = sub.add_option_function<std::string>(
      "--acc-data", [&a](const std::string& s) { a.data = calib::parse_accel_data(s); },
      "Accelerometer data: poses (still poses), tumble (the quasi-static samples of a slow "
      "motion, no still poses needed), both, or auto (poses, joined by the motion when it "
      "predicts held-out poses better; the tumble when there are no usable poses)");
  data->check(CLI::IsMember({"poses", "tumble", "both", "auto"}));
  data->default_str(std::string(calib::to_string(a.data)));
}

void add_gyro_flags(CLI::App& sub, calib::GyroCalibrationOptions& g) {
  add_choice(sub, "--gyro-output-units", g.output_units,
             std::vector<std::pair<std::string, GyroUnits>>{{"rad/s", GyroUnits::kRadPerSecond},
                                                            {"deg/s", GyroUnits::kDegPerSecond}},
             "Units of the calibrated rate: rad/s or deg/s");
  // An explicit --gyro-model without --gyro-bias keeps the still start's bias (the model as
  // before the choice existed); --gyro-bias auto chooses it whatever the model.
  auto* bias = sub.add_option_function<std::string>(
      "--gyro-bias",
      [&g](const std::string& s) {
        g.choice.vary_bias = s == "auto";
        g.fit_bias = s == "fit";
        g.bias_temperature = s == "temperature";
      },
      "Gyro bias: 'still' (mean of the still start), 'fit' (refined with the motions), "
      "'temperature' (linear in temperature, from the still start and poses; needs a "
      "temperature column) or 'auto' (still or fit, chosen by held-out motions; the default "
      "with --gyro-model auto, else still)");
  bias->check(CLI::IsMember({"auto", "still", "fit", "temperature"}));
  bias->default_str("auto");
  auto* model = sub.add_option_function<std::string>(
      "--gyro-model",
      [&g, bias](const std::string& s) {
        g.choice.vary_g_sensitivity = s == "auto";
        g.g_sensitive = s == "g-sensitive";
        if (s != "auto" && bias->count() == 0) g.choice.vary_bias = false;
      },
      "Gyro model: 'matrix' (M*(raw - b): scales, non-orthogonality and misalignment in one "
      "3x3 matrix; 'seed' is read as matrix), 'g-sensitive' (also - G*a, G from the still "
      "poses' rates against gravity) or 'auto' (the one that predicts each motion best from "
      "the fit made without it; see docs/gyro_model_choice.md)");
  model->check(CLI::IsMember({"auto", "matrix", "seed", "g-sensitive"}));
  model->default_str("auto");
}

// Flags that the options cannot hold as they stand: a file to load, a flag that turns a
// sensor off.
calib::CalibrationOptions options_of(const CalibrateArgs& args) {
  calib::CalibrationOptions o = args.options;
  o.calibrate_accel = !args.no_accel;
  if (!args.accel_from.empty()) {
    const auto given = load_calibration_spec(args.accel_from, nullptr);
    if (!given.accelerometer)
      throw InputError(fmt::format("{}: no accelerometer block", args.accel_from));
    o.accel_model_given = given.accelerometer->model;
  }
  return o;
}

void fill_summary(RunSummary& summary, const io::ImuLog& log) {
  summary.log = log.source;
  summary.samples = log.size();
  summary.rate_hz = log.rate_hz;
  summary.duration_s = log.duration_s();
  summary.warnings = log.warnings;
}

void fill_summary(RunSummary& summary, const calib::CalibrationResult& r) {
  summary.warnings.insert(summary.warnings.end(), r.warnings.begin(), r.warnings.end());
  summary.calibration = r.calibration;
  if (r.accel && r.accel->model_choice) {
    const auto& choice = *r.accel->model_choice;
    for (std::size_t i = 0; i < choice.trials.size(); ++i) {
      const auto& t = choice.trials[i];
      RunSummary::ModelTrial row;
      row.model = std::string(models::to_string(t.kind));
      row.parameters = t.parameters;
      if (t.fit) {
        row.rmse_fit = t.fit->rmse_after;
        row.rmse_held_out = t.cv.rmse;
        if (i > 0) row.t_vs_linear = t.t_vs_linear;
      }
      row.failure = t.failure;
      row.chosen = i == choice.chosen;
      summary.accel_model_choice.push_back(row);
    }
  }
  if (r.gyro && r.gyro->model_choice) {
    const auto& choice = *r.gyro->model_choice;
    for (std::size_t i = 0; i < choice.trials.size(); ++i) {
      const auto& t = choice.trials[i];
      RunSummary::ModelTrial row;
      row.model = t.name();
      row.parameters = t.parameters;
      if (t.model) {
        row.rmse_fit = t.rms_fit_deg;
        row.rmse_held_out = t.rms_held_out_deg;
        if (i > 0) row.t_vs_linear = t.t_vs_simplest;
      }
      row.failure = t.refusal;
      row.chosen = i == choice.chosen;
      summary.gyro_model_choice.push_back(row);
    }
  }
}

void run(const CalibrateArgs& args, RunSummary& summary) {
  const bool quiet = args.summary.quiet;
  std::vector<std::string> inputs = args.log.inputs();
  for (const auto* spec : {&args.compare, &args.accel_from})
    if (!spec->empty())
      for (auto& p : calibration_spec_paths(*spec)) inputs.push_back(std::move(p));
  std::vector<io::OutputPath> outputs;
  if (!args.output.empty()) outputs.push_back({"the calibration", args.output});
  if (args.report.wanted()) outputs.push_back({"the report", args.report.path()});
  check_files(inputs, outputs);
  auto report_file = args.report.open(inputs);
  const io::ImuLog log = args.log.read_log();
  fill_summary(summary, log);
  for (const auto& d : log.decisions) note(quiet, "read: " + d);
  for (const auto& w : log.warnings) note(quiet, "warning: " + w);
  if (args.no_accel && (!log.has_mag() || !args.options.calibrate_mag))
    throw InputError(fmt::format(
        "{}: --no-accel leaves nothing to calibrate ({})", log.source,
        log.has_mag() ? "--no-mag skips the magnetometer" : "the log has no magnetometer columns"));

  const calib::CalibrationResult r = calib::calibrate(log, options_of(args));
  for (const auto& n : r.notes) note(quiet, n);
  if (!args.json) {
    report::SummaryOptions so = args.summary;
    so.accel_given_by = args.accel_from;
    fmt::print("plumb {} calibrate\n{}", PLUMB_VERSION, report::calibration_summary(log, r, so));
  }
  for (const auto& w : r.warnings) note(quiet, "warning: " + w);
  fill_summary(summary, r);

  if (!args.output.empty()) {
    io::write_calibration(r.calibration, args.output, inputs);
    summary.written.push_back(args.output);
    note(quiet, fmt::format("wrote {}", args.output));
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
  sub->add_option("-o,--output", args->output, "Write the calibration file (YAML)");
  add_accel_flags(*sub, args->options);
  sub->add_flag("--poses", args->summary.show_poses, "Print the residual of every pose");
  sub->add_flag("-q,--quiet", args->summary.quiet, "Print only the summary");
  add_gyro_flags(*sub, args->options.gyro);
  sub->add_flag("--motions", args->summary.show_motions, "Print the residual of every motion");
  sub->add_option("--accel-from", args->accel_from,
                  "Use this accelerometer calibration instead of fitting one (plumb YAML or imu_tk "
                  ".calib), e.g. to calibrate the gyroscope when the poses cannot pin the "
                  "accelerometer");
  auto* no_accel = sub->add_flag(
      "--no-accel", args->no_accel,
      "Do not calibrate the accelerometer (nor the gyroscope, which needs it): the magnetometer "
      "alone, in its own frame, e.g. from a tumble with no still poses");
  sub->add_flag_callback(
      "--no-gyro", [args] { args->options.calibrate_gyro = false; },
      "Do not calibrate the gyroscope (the accelerometer and magnetometer alone)");
  sub->get_option("--accel-from")->excludes(no_accel);
  sub->get_option("--acc-model")->excludes(no_accel);
  sub->get_option("--acc-data")->excludes(no_accel);
  auto* json = sub->add_flag("--json", args->json,
                             "Print the summary as JSON on stdout instead of text, also on "
                             "failure (for scripts; see the README)");
  sub->add_option("--compare", args->compare,
                  "Compare with another calibration on this log: plumb YAML, or imu_tk "
                  "ACC.calib[,GYRO.calib] (output units m/s^2 and rad/s)")
      ->excludes(json);
  add_mag_flags(*sub, args->options);
  args->report.add_to(*sub);
  sub->callback([args] {
    RunSummary summary;
    summary.command = "calibrate";
    run_with_summary(args->json, summary, [&] { run(*args, summary); });
  });
}

}  // namespace plumb::cli
