// plumb calibrate: the accelerometer (and, with gyro columns, the gyroscope) from one log.

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <optional>

#include "calibrate_mag.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/formats/equations.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/report/calibration_report.hpp"
#include "report_output.hpp"

namespace plumb::cli {
namespace {

struct CalibrateArgs {
  LogArgs log;
  std::string output;
  std::string output_units;
  double gravity = 0;
  double threshold = 0;
  double window_s = 1.0;
  double min_pose_s = 1.0;
  double min_still_start_s = 5.0;
  bool show_poses = false;
  std::string gyro_output_units = "rad/s";
  std::string gyro_bias = "still";
  std::string gyro_model = "seed";
  bool show_motions = false;
  std::string compare;
  std::string accel_from;
  std::string acc_model = "seed9";
  bool no_accel = false;  // --no-accel: the magnetometer alone, in its own frame
  bool quiet = false;
  bool json = false;  // the summary as JSON on stdout (run_summary.hpp), no text
  MagArgs mag;
  ReportOutput report;
};

std::string fmt_vec(const Eigen::Vector3d& v, int prec = 4) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v[0], prec, v[1], prec, v[2], prec);
}

// Significant decimals for a group of numbers: 4 for O(1), more for small ones (counts).
int decimals_for(double magnitude) {
  if (!(magnitude > 0) || magnitude >= 0.1) return 4;
  return 3 + static_cast<int>(std::ceil(-std::log10(magnitude)));
}

void print_matrix(const char* name, const Eigen::Matrix3d& m, int prec) {
  for (int r = 0; r < 3; ++r)
    fmt::print("{:<4}{} {:>{w}.{p}f} {:>{w}.{p}f} {:>{w}.{p}f} {}\n", r == 0 ? name : "",
               r == 0 ? "[" : " ", m(r, 0), m(r, 1), m(r, 2), r == 2 ? "]" : "",
               fmt::arg("w", prec + 4), fmt::arg("p", prec));
}

calib::AccelCalibration fit_accel_from_args(const CalibrateArgs& args, const io::ImuLog& log) {
  calib::AccelCalibrationOptions opt;
  opt.detector.window_s = args.window_s;
  opt.detector.min_pose_s = args.min_pose_s;
  opt.detector.min_still_start_s = args.min_still_start_s;
  if (args.threshold > 0) opt.threshold_factor = args.threshold;
  if (!args.output_units.empty()) {
    auto u = parse_accel_units(args.output_units);
    if (!u || *u == AccelUnits::kCounts)
      throw CLI::ValidationError("--output-units", "expected g or m/s^2");
    opt.output_units = u;
  }
  opt.gravity = args.gravity;
  if (args.acc_model == "auto")
    opt.choose_model = true;
  else
    opt.fit.model = *models::parse_accel_model_kind(args.acc_model);  // checked by CLI11
  std::string why;
  if (!opt.detector.IsValid(&why)) throw CLI::ValidationError("detector", why);
  return calib::calibrate_accel(log, opt);
}

// The extended model's terms beside their 1-sigma.
void print_accel_extra(const models::AccelModel& m, const Eigen::VectorXd& sigma,
                       const std::string& in_u, const std::string& out_u) {
  const bool has_sigma = sigma.size() == models::extra_param_count(m.kind) && sigma.any();
  auto with_sigma = [&](const Eigen::Vector3d& v, int offset) {
    if (!has_sigma) return fmt_vec(v, 6);
    std::string out = "(";
    for (int k = 0; k < 3; ++k)
      out += fmt::format("{}{:.4g} +- {:.2g}", k ? ", " : "", v[k], sigma[offset + k]);
    return out + ")";
  };
  switch (m.kind) {
    case models::AccelModelKind::kQuadratic:
      fmt::print("q = {} per {} (y + q*y^2, y = S*(raw - b) per axis)\n",
                 with_sigma(m.quadratic, 0), out_u);
      break;
    case models::AccelModelKind::kAsymmetric: {
      fmt::print("alpha = {} (scale S*(1+alpha) for positive readings, S*(1-alpha) negative)\n",
                 with_sigma(m.asymmetry, 0));
      const int ps = decimals_for(m.scale.cwiseAbs().maxCoeff());
      fmt::print("S+ = diag{}, S- = diag{}\n",
                 fmt_vec(m.scale.cwiseProduct(Eigen::Vector3d::Ones() + m.asymmetry), ps + 1),
                 fmt_vec(m.scale.cwiseProduct(Eigen::Vector3d::Ones() - m.asymmetry), ps + 1));
      break;
    }
    case models::AccelModelKind::kTemperature:
      fmt::print("reference temperature {:.1f} degC\n", m.reference_temp_c);
      fmt::print("bias drift  beta  = {} {}/K\n", with_sigma(m.bias_temp, 0), in_u);
      fmt::print("scale drift kappa = {} 1/K\n", with_sigma(m.scale_temp, 3));
      break;
    case models::AccelModelKind::kSeed9:
      break;
  }
}

void print_accel(const CalibrateArgs& args, const io::ImuLog& log,
                 const calib::AccelCalibration& cal) {
  const auto& fit = cal.fit;
  const auto& m = fit.model;
  const std::string in_u(to_string(m.input_units)), out_u(to_string(m.output_units));
  fmt::print("accelerometer\n");
  const auto& ss = cal.still_start.range;
  fmt::print("still start: {:.2f} - {:.2f} s ({:.1f} s)\n", log.t_s[ss.begin], log.t_s[ss.end - 1],
             log.t_s[ss.end - 1] - log.t_s[ss.begin]);
  fmt::print("threshold:   {:g} x the still start's variance ({})\n", cal.threshold_factor,
             cal.threshold_auto ? "chosen: lowest residual per pose, corrected for pose count"
                                : "--threshold");
  if (cal.threshold_auto && !args.quiet) {
    std::string row1 = "  factor  ", row2 = "  poses   ", row3 = "  sigma   ";
    for (const auto& t : cal.sweep) {
      row1 += fmt::format("{:>9g}", t.factor);
      row2 += fmt::format("{:>9}", t.poses);
      row3 += t.failure.empty() && std::isfinite(t.sigma_hat) ? fmt::format("{:>9.3g}", t.sigma_hat)
                                                              : fmt::format("{:>9}", "-");
    }
    fmt::print("{}\n{}\n{}\n", row1, row2, row3);
  }
  fmt::print("units:       {} -> {}, |g| = {:.10g} {}\n", in_u, out_u, fit.gravity, out_u);
  fmt::print("poses:       {}\n", cal.poses.size());
  // The pose set's diagnostics come before any number that rests on it.
  fmt::print(
      "pose set:    {} distinct orientations; worst noise amplification {:.3g}x (a "
      "parameter's error per unit of one pose's noise; 1/sqrt(N) = {:.2f} is ideal)\n",
      fit.distinct_orientations, fit.worst_amplification,
      1.0 / std::sqrt(static_cast<double>(std::max<std::size_t>(1, cal.poses.size()))));
  if (!fit.weak_parameters.empty() || !fit.missing_orientations.empty()) {
    fmt::print("  WEAK POSE SET: the numbers below are less certain than they look\n");
    if (!fit.weak_parameters.empty())
      fmt::print("  weakly determined: {}\n", fmt::join(fit.weak_parameters, ", "));
    if (!fit.missing_orientations.empty())
      fmt::print("  add poses with {}\n", fmt::join(fit.missing_orientations, ", "));
  }
  if (cal.model_choice) fmt::print("{}", cal.model_choice->Table(out_u));
  fmt::print("model:       {}{}\n", models::to_string(m.kind),
             cal.model_choice ? " (chosen by leave-one-pose-out cross-validation)" : "");
  fmt::print("RMSE of |a| - g over {} poses: {:.6f} {} ({}) -> {:.6f} {}\n", cal.poses.size(),
             fit.rmse_before, out_u, fit.before_model, fit.rmse_after, out_u);
  if (std::isfinite(fit.rmse_held_out))
    fmt::print(
        "held out:    {:.6f} {} (leave-one-pose-out: each pose predicted by the fit "
        "without it)\n",
        fit.rmse_held_out, out_u);
  if (args.show_poses) {
    fmt::print("  pose   t [s]          samples  |a|-g before  |a|-g after\n");
    for (std::size_t i = 0; i < cal.poses.size(); ++i)
      fmt::print("  {:>4}   {:>6.1f}-{:<6.1f}  {:>7}  {:>12.6f}  {:>11.6f}\n", i + 1,
                 cal.poses[i].t_begin_s, cal.poses[i].t_end_s, cal.poses[i].samples(),
                 fit.residual_before[i], fit.residual_after[i]);
  }
  const int ps = decimals_for(m.scale.cwiseAbs().maxCoeff());
  print_matrix("T", m.T(), 4);
  fmt::print("S = diag{}\n", fmt_vec(m.scale, ps));
  fmt::print("b = {} {}\n",
             fmt_vec(m.bias, decimals_for(std::min(1.0, m.bias.cwiseAbs().maxCoeff()))), in_u);
  if (fit.sigma.any()) {
    const auto& s = fit.sigma;
    fmt::print("1-sigma: b {} {}, S {}, T (t_yx, t_zx, t_zy) {}\n",
               fmt_vec(s.segment<3>(0), decimals_for(s.segment<3>(0).maxCoeff()) + 1), in_u,
               fmt_vec(s.segment<3>(3), decimals_for(s.segment<3>(3).maxCoeff()) + 1),
               fmt_vec(s.segment<3>(6), decimals_for(s.segment<3>(6).maxCoeff()) + 1));
  }
  print_accel_extra(m, fit.extra_sigma, in_u, out_u);
  fmt::print("compensation (acc_n raw in {}, ACC_f calibrated in {}{}):\n", in_u, out_u,
             m.needs_temperature() ? ", temp in degC" : "");
  for (const auto& e : formats::accel_equations(m)) fmt::print("  {}\n", e);
}

io::AccelBlock accel_block(const calib::AccelCalibration& cal) {
  const auto& fit = cal.fit;
  io::AccelBlock block;
  block.model = fit.model;
  if (fit.sigma.any()) block.sigma = fit.sigma;
  if (fit.sigma.any() && fit.extra_sigma.size() > 0) block.extra_sigma = fit.extra_sigma;
  io::AccelFitInfo info;
  info.poses = cal.poses.size();
  info.rmse_before = fit.rmse_before;
  info.rmse_after = fit.rmse_after;
  info.before_model = fit.before_model;
  info.gravity = fit.gravity;
  info.threshold_factor = cal.threshold_factor;
  info.units = fit.model.output_units;
  if (std::isfinite(fit.rmse_held_out)) info.rmse_held_out = fit.rmse_held_out;
  block.fit = std::move(info);
  return block;
}

void print_gyro(const CalibrateArgs& args, const calib::GyroCalibration& g, AccelUnits acc_units) {
  const auto& m = g.model;
  const std::string in_u(to_string(m.input_units)), out_u(to_string(m.output_units));
  fmt::print("gyroscope (in the accelerometer frame)\n");
  const bool gs = m.g_sensitive();
  fmt::print("bias ({}): {} {}\n",
             args.gyro_bias == "fit" ? "fitted"
             : gs                    ? "from the still poses, with G"
                                     : "mean of the still start",
             fmt_vec(m.bias, decimals_for(std::min(1.0, m.bias.cwiseAbs().maxCoeff()))), in_u);
  fmt::print("motions:     {} used of {}\n", g.motions_used, g.motions.size());
  fmt::print("gravity-prediction error (RMS over {} motions): {:.4f} deg ({}) -> {:.4f} deg\n",
             g.motions_used, g.rms_before_deg, g.before_model, g.rms_after_deg);
  if (args.show_motions) {
    fmt::print("  motion   t [s]          turned [deg]  before [deg]  after [deg]\n");
    for (const auto& mo : g.motions)
      fmt::print("  {:>2}->{:<3} {:>6.1f}-{:<6.1f}  {:>12.1f}  {:>12.3f}  {:>11.3f}{}\n",
                 mo.from_pose + 1, mo.to_pose + 1, mo.t_begin_s, mo.t_end_s, mo.rotation_deg,
                 mo.residual_before_deg, mo.residual_after_deg,
                 mo.used ? "" : "  (left out: " + mo.left_out_because + ")");
  }
  print_matrix("M", m.matrix, decimals_for(m.matrix.cwiseAbs().maxCoeff()));
  const auto d = m.decompose();
  fmt::print("  = R * T * S: scale {}, non-orthogonality {}, misalignment yaw/pitch/roll {} deg\n",
             fmt_vec(d.scale, decimals_for(d.scale.cwiseAbs().maxCoeff())),
             fmt_vec(d.nonorthogonality), fmt_vec(d.euler_zyx_rad * kDegPerRad, 3));
  if (g.sigma.tail<9>().any()) {
    Eigen::Matrix3d sm;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sm(r, c) = g.sigma[3 + 3 * r + c];
    fmt::print("1-sigma of M: max {:.3g} {} per {}\n", sm.maxCoeff(), out_u, in_u);
  }
  if (g.pose_rates && g.pose_rates->poses > 0) {
    const auto& p = *g.pose_rates;
    fmt::print(
        "still-pose rates: RMS spread {:.3g} {} over {} poses, {:.3g} {} about b + G*a "
        "(F = {:.1f})\n",
        p.spread_constant, out_u, p.poses, p.spread_linear, out_u, p.f_statistic);
  }
  if (gs) {
    print_matrix("G", m.g_sensitivity, decimals_for(m.g_sensitivity.cwiseAbs().maxCoeff()));
    fmt::print("  g-sensitivity [{} per m/s^2]; 1-sigma max {:.2g}\n", out_u,
               g.g_sensitivity_sigma.maxCoeff());
  }
  if (g.bias_vs_temperature) {
    const auto& l = *g.bias_vs_temperature;
    fmt::print(
        "bias vs temperature: {} {}/K (1-sigma {}) about {:.1f} degC (span {:.2f} K, {} "
        "points){}\n",
        fmt_vec(l.slope, 5), in_u, fmt_vec(l.slope_sigma, 5), l.ref_temp_c, l.span_c, l.points,
        m.temperature_compensated() ? ": modelled, every rate corrected at its temperature"
                                    : "; --gyro-bias temperature models it");
  }
  fmt::print(
      "compensation (gyr_n raw in {}, GYR_f calibrated in {}{}):\n", in_u, out_u,
      gs ? fmt::format(", ACC_f the calibrated accelerometer in {}", to_string(acc_units)) : "");
  for (const auto& e :
       formats::gyro_equations(m, -1, accel_factor(acc_units, AccelUnits::kMetersPerSecond2)))
    fmt::print("  {}\n", e);
}

io::GyroBlock gyro_block(const calib::GyroCalibration& g) {
  io::GyroBlock b;
  b.model = g.model;
  if (g.sigma.any()) b.sigma = g.sigma;
  if (g.model.g_sensitive()) b.g_sensitivity_sigma = g.g_sensitivity_sigma;
  if (g.model.temperature_compensated()) b.bias_temp_sigma = g.bias_temp_sigma;
  b.fit = io::GyroFitInfo{g.motions_used, g.rms_before_deg, g.rms_after_deg};
  return b;
}

void run(const CalibrateArgs& args, RunSummary& summary) {
  auto report_file = args.report.open(args.log.inputs());
  const io::ImuLog log = args.log.read();
  summary.log = log.source;
  summary.samples = log.size();
  summary.rate_hz = log.rate_hz;
  summary.duration_s = log.duration_s();
  summary.warnings = log.warnings;
  for (const auto& d : log.decisions) note(args.quiet, "read: " + d);
  for (const auto& w : log.warnings) note(args.quiet, "warning: " + w);
  if (!log.has_accel() && !log.has_mag())
    throw InputError(
        fmt::format("{}: no accelerometer or magnetometer columns to calibrate", log.source));
  if (args.no_accel && (!log.has_mag() || args.mag.skip))
    throw InputError(fmt::format(
        "{}: --no-accel leaves nothing to calibrate ({})", log.source,
        log.has_mag() ? "--no-mag skips the magnetometer" : "the log has no magnetometer columns"));
  const bool fit_accel = log.has_accel() && !args.no_accel;

  // Fit everything first, so a sensor the data cannot support stops plumb before any number
  // is printed or written.
  std::optional<calib::AccelCalibration> acc;
  if (fit_accel && !args.accel_from.empty()) {
    const auto given = load_calibration_spec(args.accel_from, nullptr);
    if (!given.accelerometer)
      throw InputError(fmt::format("{}: no accelerometer block", args.accel_from));
    calib::AccelCalibrationOptions d;
    d.detector.window_s = args.window_s;
    d.detector.min_pose_s = args.min_pose_s;
    d.detector.min_still_start_s = args.min_still_start_s;
    acc = calib::accel_with_known_model(log, given.accelerometer->model, d.detector,
                                        args.threshold > 0 ? args.threshold : 6.0);
  } else if (fit_accel) {
    try {
      acc = fit_accel_from_args(args, log);
    } catch (const DataError& e) {
      // The magnetometer's fit does not need the accelerometer's: say how to get it alone.
      if (!log.has_mag() || args.mag.skip) throw;
      throw DataError(std::string(e.what()) +
                      "; to calibrate the magnetometer alone (in its own frame), add --no-accel");
    }
  }
  for (const auto& n : acc ? acc->notes : std::vector<std::string>{}) note(args.quiet, n);
  std::optional<calib::GyroCalibration> gyr;
  if (log.has_gyro() && args.no_accel)
    note(args.quiet,
         "gyroscope: not calibrated (--no-accel: its fit needs the accelerometer's gravity)");
  if (log.has_gyro() && acc) {
    calib::GyroCalibrationOptions go;
    const auto u = parse_gyro_units(args.gyro_output_units);
    if (!u || *u == GyroUnits::kCounts)
      throw CLI::ValidationError("--gyro-output-units", "expected rad/s or deg/s");
    go.output_units = *u;
    go.fit_bias = args.gyro_bias == "fit";
    go.bias_temperature = args.gyro_bias == "temperature";
    go.g_sensitive = args.gyro_model == "g-sensitive";
    gyr = calib::calibrate_gyro(log, *acc, go);
    for (const auto& n : gyr->notes) note(args.quiet, n);
  }
  const std::optional<calib::MagCalibration> mag =
      fit_mag_from_args(log, args.mag, acc ? &*acc : nullptr);
  for (const auto& n : mag ? mag->notes : std::vector<std::string>{}) note(args.quiet, n);

  const bool text = !args.json;
  if (text) {
    fmt::print("plumb {} calibrate\n", PLUMB_VERSION);
    fmt::print("log:         {} ({} samples, {:.1f} Hz, {:.1f} s)\n", log.source, log.size(),
               log.rate_hz, log.duration_s());
  }
  io::CalibrationFile file;
  file.generator = std::string("plumb ") + PLUMB_VERSION;
  if (acc && !args.accel_from.empty()) {
    if (text)
      fmt::print("accelerometer: given by {} (not fitted); {} poses; RMSE of |a| - g {:.6f} {}\n",
                 args.accel_from, acc->poses.size(), acc->fit.rmse_after,
                 to_string(acc->fit.model.output_units));
    io::AccelBlock given;
    given.model = acc->fit.model;
    file.accelerometer = given;
  } else if (acc) {
    if (text) print_accel(args, log, *acc);
    file.accelerometer = accel_block(*acc);
    for (const auto& w : acc->fit.warnings) note(args.quiet, "warning: " + w);
  }
  if (gyr) {
    if (text) print_gyro(args, *gyr, acc->fit.model.output_units);
    file.gyroscope = gyro_block(*gyr);
    for (const auto& w : gyr->warnings) note(args.quiet, "warning: " + w);
  }
  if (mag) {
    if (text) print_mag(*mag);
    file.magnetometer = mag_block(*mag);
    for (const auto& w : mag->warnings) note(args.quiet, "warning: " + w);
  }

  auto add_warnings = [&summary](const std::vector<std::string>& w) {
    summary.warnings.insert(summary.warnings.end(), w.begin(), w.end());
  };
  if (acc) add_warnings(acc->fit.warnings);
  if (gyr) add_warnings(gyr->warnings);
  if (mag) add_warnings(mag->warnings);
  summary.calibration = file;
  if (acc && acc->model_choice)
    for (std::size_t i = 0; i < acc->model_choice->trials.size(); ++i) {
      const auto& t = acc->model_choice->trials[i];
      RunSummary::ModelTrial row;
      row.model = std::string(models::to_string(t.kind));
      row.parameters = t.parameters;
      if (t.fit) {
        row.rmse_fit = t.fit->rmse_after;
        row.rmse_held_out = t.cv.rmse;
        if (i > 0) row.t_vs_seed9 = t.t_vs_seed9;
      }
      row.failure = t.failure;
      row.chosen = i == acc->model_choice->chosen;
      summary.accel_model_choice.push_back(row);
    }

  if (!args.output.empty()) {
    io::write_file_atomic(args.output, io::to_yaml(file), args.log.inputs());
    summary.written.push_back(args.output);
    note(args.quiet, fmt::format("wrote {}", args.output));
  }
  if (report_file) {
    report::ReportOptions ro;
    ro.command = command_line();
    args.report.write(std::move(report_file),
                      report::calibration_report(log, acc ? &*acc : nullptr, gyr ? &*gyr : nullptr,
                                                 mag ? &*mag : nullptr, ro),
                      args.quiet);
  }
  if (!args.compare.empty() && file.accelerometer)
    print_comparison(file, load_calibration_spec(args.compare, &file), log, "this calibration",
                     args.compare);
}

}  // namespace

void add_calibrate(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* sub = app.add_subcommand(
      "calibrate", "Calibrate the accelerometer (and gyroscope, magnetometer) from one recording");
  args->log.add_to(*sub);
  sub->add_option("-o,--output", args->output, "Write the calibration file (YAML)");
  sub->add_option(
      "--output-units", args->output_units,
      "Units of the calibrated acceleration: g or m/s^2 (default: input units, g for counts)");
  sub->add_option("--gravity", args->gravity,
                  "|g| in the output units (default 1 g or 9.80665 m/s^2)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--threshold", args->threshold,
                  "Still threshold, x the still start's variance (default: chosen by a sweep)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--window", args->window_s, "Variance window [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-pose", args->min_pose_s, "Shortest still pose kept [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-still-start", args->min_still_start_s, "Shortest still start [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag("--poses", args->show_poses, "Print the residual of every pose");
  sub->add_flag("-q,--quiet", args->quiet, "Print only the summary");
  sub->add_option("--gyro-output-units", args->gyro_output_units,
                  "Units of the calibrated rate: rad/s or deg/s")
      ->capture_default_str();
  sub->add_option(
         "--gyro-bias", args->gyro_bias,
         "Gyro bias: 'still' (mean of the still start), 'fit' (refined with the motions) or "
         "'temperature' (linear in temperature, from the still start and poses; needs a "
         "temperature column)")
      ->capture_default_str()
      ->check(CLI::IsMember({"still", "fit", "temperature"}));
  sub->add_option("--gyro-model", args->gyro_model,
                  "Gyro model: 'seed' (M*(raw - b)) or 'g-sensitive' (also - G*a, G from the "
                  "still poses' rates against gravity)")
      ->capture_default_str()
      ->check(CLI::IsMember({"seed", "g-sensitive"}));
  sub->add_flag("--motions", args->show_motions, "Print the residual of every motion");
  sub->add_option("--acc-model", args->acc_model,
                  "Accelerometer model: seed9 (T*S*(raw - b)), quadratic, asymmetric, temperature "
                  "(needs a temperature column), or auto (chosen by leave-one-pose-out "
                  "cross-validation)")
      ->capture_default_str()
      ->check(CLI::IsMember({"seed9", "quadratic", "asymmetric", "temperature", "auto"}));
  sub->add_option("--accel-from", args->accel_from,
                  "Use this accelerometer calibration instead of fitting one (plumb YAML or imu_tk "
                  ".calib), e.g. to calibrate the gyroscope when the poses cannot pin the "
                  "accelerometer");
  auto* no_accel = sub->add_flag(
      "--no-accel", args->no_accel,
      "Do not calibrate the accelerometer (nor the gyroscope, which needs it): the magnetometer "
      "alone, in its own frame, e.g. from a tumble with no still poses");
  sub->get_option("--accel-from")->excludes(no_accel);
  sub->get_option("--acc-model")->excludes(no_accel);
  auto* json = sub->add_flag("--json", args->json,
                             "Print the summary as JSON on stdout instead of text, also on "
                             "failure (for scripts; see the README)");
  sub->add_option("--compare", args->compare,
                  "Compare with another calibration on this log: plumb YAML, or imu_tk "
                  "ACC.calib[,GYRO.calib] (output units m/s^2 and rad/s)")
      ->excludes(json);
  args->mag.add_to(*sub);
  args->report.add_to(*sub);
  sub->callback([args] {
    RunSummary summary;
    summary.command = "calibrate";
    run_with_summary(args->json, summary, [&] { run(*args, summary); });
  });
}

}  // namespace plumb::cli
