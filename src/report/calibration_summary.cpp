#include "plumb/report/calibration_summary.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iterator>

#include "plumb/formats/equations.hpp"

namespace plumb::report {
namespace {

using Out = std::back_insert_iterator<std::string>;

std::string fmt_vec(const Eigen::Vector3d& v, int prec = 4) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v[0], prec, v[1], prec, v[2], prec);
}

// Significant decimals for a group of numbers: 4 for O(1), more for small ones (counts).
int decimals_for(double magnitude) {
  if (!(magnitude > 0) || magnitude >= 0.1) return 4;
  return 3 + static_cast<int>(std::ceil(-std::log10(magnitude)));
}

void print_matrix(Out& out, const char* name, const Eigen::Matrix3d& m, int prec) {
  for (int r = 0; r < 3; ++r)
    fmt::format_to(out, "{:<4}{} {:>{w}.{p}f} {:>{w}.{p}f} {:>{w}.{p}f} {}\n", r == 0 ? name : "",
                   r == 0 ? "[" : " ", m(r, 0), m(r, 1), m(r, 2), r == 2 ? "]" : "",
                   fmt::arg("w", prec + 4), fmt::arg("p", prec));
}

// The extended model's terms beside their 1-sigma.
void print_accel_extra(Out& out, const models::AccelModel& m, const Eigen::VectorXd& sigma,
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
      fmt::format_to(out, "q = {} per {} (y + q*y^2, y = S*(raw - b) per axis)\n",
                     with_sigma(m.quadratic, 0), out_u);
      break;
    case models::AccelModelKind::kAsymmetric: {
      fmt::format_to(out,
                     "alpha = {} (scale S*(1+alpha) for positive readings, S*(1-alpha) negative)\n",
                     with_sigma(m.asymmetry, 0));
      const int ps = decimals_for(m.scale.cwiseAbs().maxCoeff());
      fmt::format_to(out, "S+ = diag{}, S- = diag{}\n",
                     fmt_vec(m.scale.cwiseProduct(Eigen::Vector3d::Ones() + m.asymmetry), ps + 1),
                     fmt_vec(m.scale.cwiseProduct(Eigen::Vector3d::Ones() - m.asymmetry), ps + 1));
      break;
    }
    case models::AccelModelKind::kTemperature:
      fmt::format_to(out, "reference temperature {:.1f} degC\n", m.reference_temp_c);
      fmt::format_to(out, "bias drift  beta  = {} {}/K\n", with_sigma(m.bias_temp, 0), in_u);
      fmt::format_to(out, "scale drift kappa = {} 1/K\n", with_sigma(m.scale_temp, 3));
      break;
    case models::AccelModelKind::kLinear:
      break;
  }
}

// The quasi-static windows of a motion the fit used (docs/accel_tumble.md).
void print_quasi_static(Out& out, const calib::AccelCalibration& cal, const std::string& out_u) {
  const auto& q = cal.quasi_static_summary;
  fmt::format_to(out,
                 "quasi-static: {} of {} windows kept, {} rejected; scatter beyond noise {:.3g} "
                 "{}; correlation x{:.2f}; {}; still poses' variance x{:.2f}\n",
                 q.quasi_static, q.windows, q.rejected, q.motion_sigma, out_u, q.correlation,
                 calib::weight_cap_text(q), q.pose_scale);
  fmt::format_to(out, "  RMSE of |a| - g over the {} windows fitted: {:.6f} -> {:.6f} {}\n",
                 cal.quasi_static.size(), q.rmse_before, q.rmse_after, out_u);
}

// T, S, b, their 1-sigma, the extra terms and the compensation equations.
void print_accel_model(Out& out, const calib::AccelCalibration& cal, const std::string& in_u,
                       const std::string& out_u) {
  const auto& fit = cal.fit;
  const auto& m = fit.model;
  const int ps = decimals_for(m.scale.cwiseAbs().maxCoeff());
  print_matrix(out, "T", m.T(), 4);
  fmt::format_to(out, "S = diag{}\n", fmt_vec(m.scale, ps));
  fmt::format_to(out, "b = {} {}\n",
                 fmt_vec(m.bias, decimals_for(std::min(1.0, m.bias.cwiseAbs().maxCoeff()))), in_u);
  if (fit.sigma.any()) {
    const auto& s = fit.sigma;
    fmt::format_to(out, "1-sigma: b {} {}, S {}, T (t_yx, t_zx, t_zy) {}\n",
                   fmt_vec(s.segment<3>(0), decimals_for(s.segment<3>(0).maxCoeff()) + 1), in_u,
                   fmt_vec(s.segment<3>(3), decimals_for(s.segment<3>(3).maxCoeff()) + 1),
                   fmt_vec(s.segment<3>(6), decimals_for(s.segment<3>(6).maxCoeff()) + 1));
  }
  print_accel_extra(out, m, fit.extra_sigma, in_u, out_u);
  fmt::format_to(out, "compensation (acc_n raw in {}, ACC_f calibrated in {}{}):\n", in_u, out_u,
                 m.needs_temperature() ? ", temp in degC" : "");
  for (const auto& e : formats::accel_equations(m)) fmt::format_to(out, "  {}\n", e);
}

void print_accel(Out& out, const SummaryOptions& args, const io::ImuLog& log,
                 const calib::AccelCalibration& cal) {
  const auto& fit = cal.fit;
  const auto& m = fit.model;
  const std::string in_u(to_string(m.input_units)), out_u(to_string(m.output_units));
  fmt::format_to(out, "accelerometer\n");
  fmt::format_to(out, "data:        {} ({})\n", calib::to_string(cal.data),
                 calib::describe(cal.data_choice, out_u));
  if (!cal.quasi_static.empty()) print_quasi_static(out, cal, out_u);
  if (cal.data == calib::AccelData::kTumble) {
    fmt::format_to(out, "units:       {} -> {}, |g| = {:.10g} {}\n", in_u, out_u, fit.gravity,
                   out_u);
    print_accel_model(out, cal, in_u, out_u);
    return;
  }
  const auto& ss = cal.still_start.range;
  const bool quiet = cal.still_start.rule == detect::StillRule::kQuietestWindows;
  fmt::format_to(out, "still start: {:.2f} - {:.2f} s ({:.1f} s){}\n", log.t_s[ss.begin],
                 log.t_s[ss.end - 1], log.t_s[ss.end - 1] - log.t_s[ss.begin],
                 quiet ? ", the first still interval (no still start)" : "");
  fmt::format_to(
      out, "threshold:   {:g} x the {} ({})\n", cal.threshold_factor,
      quiet ? "quietest windows' variance" : "still start's variance",
      cal.threshold_auto ? "chosen: lowest residual per pose, corrected for pose count" : "given");
  if (cal.threshold_auto && !args.quiet) {
    std::string row1 = "  factor  ", row2 = "  poses   ", row3 = "  sigma   ";
    for (const auto& t : cal.sweep) {
      row1 += fmt::format("{:>9g}", t.factor);
      row2 += fmt::format("{:>9}", t.poses);
      row3 += t.failure.empty() && std::isfinite(t.sigma_hat) ? fmt::format("{:>9.3g}", t.sigma_hat)
                                                              : fmt::format("{:>9}", "-");
    }
    fmt::format_to(out, "{}\n{}\n{}\n", row1, row2, row3);
  }
  fmt::format_to(out, "units:       {} -> {}, |g| = {:.10g} {}\n", in_u, out_u, fit.gravity, out_u);
  fmt::format_to(out, "poses:       {}\n", cal.poses.size());
  // The pose set's diagnostics come before any number that rests on it.
  fmt::format_to(out,
                 "pose set:    {} distinct orientations; worst noise amplification {:.3g}x (a "
                 "parameter's error per unit of one pose's noise; 1/sqrt(N) = {:.2f} is ideal)\n",
                 fit.distinct_orientations, fit.worst_amplification,
                 1.0 / std::sqrt(static_cast<double>(std::max<std::size_t>(1, cal.poses.size()))));
  if (!fit.weak_parameters.empty() || !fit.missing_orientations.empty()) {
    fmt::format_to(out, "  WEAK POSE SET: the numbers below are less certain than they look\n");
    if (!fit.weak_parameters.empty())
      fmt::format_to(out, "  weakly determined: {}\n", fmt::join(fit.weak_parameters, ", "));
    if (!fit.missing_orientations.empty())
      fmt::format_to(out, "  add poses with {}\n", fmt::join(fit.missing_orientations, ", "));
  }
  if (cal.model_choice)
    fmt::format_to(out, "{}", accel_model_choice_table(*cal.model_choice, out_u));
  fmt::format_to(out, "model:       {}{}\n", models::to_string(m.kind),
                 cal.model_choice ? " (chosen by leave-one-pose-out cross-validation)" : "");
  fmt::format_to(out, "RMSE of |a| - g over {} poses: {:.6f} {} ({}) -> {:.6f} {}\n",
                 cal.poses.size(), fit.rmse_before, out_u, calib::to_string(fit.before_model),
                 fit.rmse_after, out_u);
  if (std::isfinite(fit.rmse_held_out))
    fmt::format_to(out,
                   "held out:    {:.6f} {} (leave-one-pose-out: each pose predicted by the fit "
                   "without it)\n",
                   fit.rmse_held_out, out_u);
  if (args.show_poses) {
    fmt::format_to(out, "  pose   t [s]          samples  |a|-g before  |a|-g after\n");
    for (std::size_t i = 0; i < cal.poses.size(); ++i)
      fmt::format_to(out, "  {:>4}   {:>6.1f}-{:<6.1f}  {:>7}  {:>12.6f}  {:>11.6f}\n", i + 1,
                     cal.poses[i].t_begin_s, cal.poses[i].t_end_s, cal.poses[i].samples(),
                     fit.residual_before[i], fit.residual_after[i]);
  }
  print_accel_model(out, cal, in_u, out_u);
}

void print_gyro(Out& out, const SummaryOptions& args, const calib::GyroCalibration& g,
                AccelUnits acc_units) {
  const auto& m = g.model;
  const std::string in_u(to_string(m.input_units)), out_u(to_string(m.output_units));
  fmt::format_to(out, "gyroscope (in the accelerometer frame)\n");
  const bool gs = m.g_sensitive();
  fmt::format_to(out, "bias ({}): {} {}\n",
                 g.bias_fitted ? "fitted"
                 : gs          ? "from the still poses, with G"
                               : "mean of the still start",
                 fmt_vec(m.bias, decimals_for(std::min(1.0, m.bias.cwiseAbs().maxCoeff()))), in_u);
  fmt::format_to(out, "motions:     {} used of {}\n", g.motions_used, g.motions.size());
  if (g.model_choice) fmt::format_to(out, "{}", gyro_model_choice_table(*g.model_choice));
  fmt::format_to(out, "model:       {}{}\n", gs ? "g-sensitive" : "matrix",
                 g.model_choice ? " (chosen by leave-one-motion-out cross-validation)" : "");
  fmt::format_to(
      out, "gravity-prediction error (RMS over {} motions): {:.4f} deg ({}) -> {:.4f} deg\n",
      g.motions_used, g.rms_before_deg, calib::to_string(g.before_model), g.rms_after_deg);
  if (args.show_motions) {
    fmt::format_to(out, "  motion   t [s]          turned [deg]  before [deg]  after [deg]\n");
    for (const auto& mo : g.motions)
      fmt::format_to(out, "  {:>2}->{:<3} {:>6.1f}-{:<6.1f}  {:>12.1f}  {:>12.3f}  {:>11.3f}{}\n",
                     mo.from_pose + 1, mo.to_pose + 1, mo.t_begin_s, mo.t_end_s, mo.rotation_deg,
                     mo.residual_before_deg, mo.residual_after_deg,
                     mo.used ? "" : "  (left out: " + calib::left_out_reason(mo) + ")");
  }
  print_matrix(out, "M", m.matrix, decimals_for(m.matrix.cwiseAbs().maxCoeff()));
  const auto d = m.decompose();
  fmt::format_to(
      out, "  = R * T * S: scale {}, non-orthogonality {}, misalignment yaw/pitch/roll {} deg\n",
      fmt_vec(d.scale, decimals_for(d.scale.cwiseAbs().maxCoeff())), fmt_vec(d.nonorthogonality),
      fmt_vec(d.euler_zyx_rad * kDegPerRad, 3));
  if (g.sigma.tail<9>().any()) {
    Eigen::Matrix3d sm;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sm(r, c) = g.sigma[3 + 3 * r + c];
    fmt::format_to(out, "1-sigma of M: max {:.3g} {} per {}\n", sm.maxCoeff(), out_u, in_u);
  }
  if (g.pose_rates && g.pose_rates->poses > 0) {
    const auto& p = *g.pose_rates;
    fmt::format_to(out,
                   "still-pose rates: RMS spread {:.3g} {} over {} poses, {:.3g} {} about b + G*a "
                   "(F = {:.1f})\n",
                   p.spread_constant, out_u, p.poses, p.spread_linear, out_u, p.f_statistic);
  }
  if (gs) {
    print_matrix(out, "G", m.g_sensitivity, decimals_for(m.g_sensitivity.cwiseAbs().maxCoeff()));
    fmt::format_to(out, "  g-sensitivity [{} per m/s^2]; 1-sigma max {:.2g}\n", out_u,
                   g.g_sensitivity_sigma.maxCoeff());
  }
  if (g.bias_vs_temperature) {
    const auto& l = *g.bias_vs_temperature;
    fmt::format_to(
        out,
        "bias vs temperature: {} {}/K (1-sigma {}) about {:.1f} degC (span {:.2f} K, {} "
        "points){}\n",
        fmt_vec(l.slope, 5), in_u, fmt_vec(l.slope_sigma, 5), l.ref_temp_c, l.span_c, l.points,
        m.temperature_compensated() ? ": modelled, every rate corrected at its temperature"
                                    : "; not modelled");
  }
  fmt::format_to(
      out, "compensation (gyr_n raw in {}, GYR_f calibrated in {}{}):\n", in_u, out_u,
      gs ? fmt::format(", ACC_f the calibrated accelerometer in {}", to_string(acc_units)) : "");
  for (const auto& e :
       formats::gyro_equations(m, -1, accel_factor(acc_units, AccelUnits::kMetersPerSecond2)))
    fmt::format_to(out, "  {}\n", e);
}

std::string vec3(const Eigen::Vector3d& v, int prec) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v[0], prec, v[1], prec, v[2], prec);
}

// Decimals that show about five significant digits of the largest entry.
int decimals(double magnitude) {
  if (!(magnitude > 0)) return 4;
  return std::max(0, 4 - static_cast<int>(std::floor(std::log10(magnitude))));
}

// The matrix, and beside it its entries' 1-sigma (two significant digits) when there are any.
void print_mat(Out& out, const char* name, const Eigen::Matrix3d& m, const Eigen::Matrix3d& sigma) {
  const int p = decimals(m.cwiseAbs().maxCoeff());
  for (int r = 0; r < 3; ++r) {
    std::string line = fmt::format(
        "{:<6}{} {:>{w}.{p}f} {:>{w}.{p}f} {:>{w}.{p}f} {}", r == 0 ? name : "", r == 0 ? "[" : " ",
        m(r, 0), m(r, 1), m(r, 2), r == 2 ? "]" : " ", fmt::arg("w", p + 6), fmt::arg("p", p));
    if (sigma.any())
      line += fmt::format("  {} {:>8.2g} {:>8.2g} {:>8.2g} {}", r == 0 ? "1-sigma [" : "         ",
                          sigma(r, 0), sigma(r, 1), sigma(r, 2), r == 2 ? "]" : "");
    fmt::format_to(out, "{}\n", line);
  }
}

void print_mag(Out& out, const calib::MagCalibration& cal) {
  const auto& m = cal.model;
  const std::string in_u(to_string(m.input_units));
  fmt::format_to(out, "magnetometer{}\n",
                 m.aligned_to_accelerometer ? " (in the accelerometer frame)" : "");
  fmt::format_to(out, "units:       {} -> |m| = {:.10g}\n", in_u, m.field_norm);
  fmt::format_to(out, "samples:     {} ({} spikes beyond {:.3g} % of the field)\n", cal.samples,
                 cal.rejected, cal.robust_threshold_percent);
  fmt::format_to(out, "RMS of |m| - r: {:.3f} % ({}) -> {:.3f} % ({:.3f} % without the spikes)\n",
                 cal.rmse_before_percent, calib::to_string(cal.before_model),
                 cal.rmse_after_percent, cal.rmse_after_inliers_percent);
  fmt::format_to(out, "coverage:    {:.0f} % of {} directions{}\n", 100 * cal.coverage,
                 cal.coverage_directions,
                 cal.missing_directions.empty()
                     ? std::string()
                     : fmt::format(" (no samples with {} along the field)",
                                   fmt::join(cal.missing_directions, ", ")));
  fmt::format_to(out, "cond(A):     {:.4g} (longest / shortest radius of the raw ellipsoid)\n",
                 cal.condition);
  const int hp = decimals(std::max(1.0, m.offset.cwiseAbs().maxCoeff()));
  fmt::format_to(out, "h = {} {}  (1-sigma {})\n", vec3(m.offset, std::min(hp, 6)), in_u,
                 vec3(cal.offset_sigma, std::min(hp + 1, 7)));
  print_mat(out, m.aligned_to_accelerometer ? "R*A" : "A", m.matrix, cal.model_matrix_sigma);
  if (cal.alignment) {
    const auto& a = *cal.alignment;
    fmt::format_to(
        out,
        "alignment:   {} samples ({}): dip {:.2f} deg (1-sigma {:.2g}), spread {:.2f} deg ({:.2f} "
        "deg unaligned)\n",
        a.samples, calib::describe(a), a.dip_deg, a.dip_sigma_deg, a.dip_spread_deg,
        a.dip_spread_before_deg);
    const Eigen::AngleAxisd aa(a.R_a_m);
    fmt::format_to(
        out, "R_a_m:       {:.2f} deg about {}  (1-sigma about x, y, z: {} deg)\n",
        aa.angle() * kDegPerRad, vec3(aa.axis(), 3),
        fmt::format("({:.2g}, {:.2g}, {:.2g})", a.rotation_sigma_rad[0] * kDegPerRad,
                    a.rotation_sigma_rad[1] * kDegPerRad, a.rotation_sigma_rad[2] * kDegPerRad));
  }
  fmt::format_to(out, "compensation (mag_n raw in {}, MAG_f calibrated):\n", in_u);
  for (int r = 0; r < 3; ++r) {
    const double c = -(m.matrix.row(r) * m.offset)(0);
    fmt::format_to(out, "  MAG_f{} = {:.6g}*mag_nx {:+.6g}*mag_ny {:+.6g}*mag_nz {:+.6g}\n",
                   "xyz"[r], m.matrix(r, 0), m.matrix(r, 1), m.matrix(r, 2), c);
  }
}

}  // namespace

bool SummaryOptions::IsValid(std::string* /*error*/) const { return true; }

std::string log_extent(const io::ImuLog& log) {
  if (log.size() == 0 && log.mag_t_s.size() > 1) {
    const double span = log.mag_t_s.back() - log.mag_t_s.front();
    return fmt::format("{} ({} magnetometer samples, {:.1f} Hz, {:.1f} s)", log.source,
                       log.mag_t_s.size(), static_cast<double>(log.mag_t_s.size() - 1) / span,
                       span);
  }
  return fmt::format("{} ({} samples, {:.1f} Hz, {:.1f} s)", log.source, log.size(), log.rate_hz,
                     log.duration_s());
}

std::string calibration_summary(const io::ImuLog& log, const calib::CalibrationResult& r,
                                const SummaryOptions& options) {
  std::string text;
  Out out(text);
  fmt::format_to(out, "log:         {}\n", log_extent(log));
  for (const auto* src : {&log.imu_source, &log.mag_source})
    if (src->stage != io::AutopilotStage::kNotAutopilot)
      fmt::format_to(out, "read from:   {} ({})\n", src->message, to_string(src->stage));
  if (r.accel && r.accel_given)
    fmt::format_to(out,
                   "accelerometer: given by {} (not fitted); {} poses; RMSE of |a| - g {:.6f} {}\n",
                   options.accel_given_by, r.accel->poses.size(), r.accel->fit.rmse_after,
                   to_string(r.accel->fit.model.output_units));
  else if (r.accel)
    print_accel(out, options, log, *r.accel);
  if (r.gyro) print_gyro(out, options, *r.gyro, r.accel->fit.model.output_units);
  if (r.mag) print_mag(out, *r.mag);
  return text;
}

std::vector<ModelChoiceRow> model_choice_rows(const calib::AccelModelChoice& choice) {
  std::vector<ModelChoiceRow> rows;
  for (std::size_t i = 0; i < choice.trials.size(); ++i) {
    const auto& t = choice.trials[i];
    ModelChoiceRow row{std::string(models::to_string(t.kind)),
                       t.parameters,
                       {},
                       {},
                       {},
                       t.failure,
                       i == choice.chosen};
    if (t.fit) {
      row.rmse_fit = t.fit->rmse_after;
      row.rmse_held_out = t.cv.rmse;
      if (i > 0) row.t_vs_simplest = t.t_vs_linear;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<ModelChoiceRow> model_choice_rows(const calib::GyroModelChoice& choice) {
  std::vector<ModelChoiceRow> rows;
  for (std::size_t i = 0; i < choice.trials.size(); ++i) {
    const auto& t = choice.trials[i];
    ModelChoiceRow row{t.name(), t.parameters, {}, {}, {}, t.failure, i == choice.chosen};
    if (t.model) {
      row.rmse_fit = t.rms_fit_deg;
      row.rmse_held_out = t.rms_held_out_deg;
      if (i > 0) row.t_vs_simplest = t.t_vs_simplest;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string accel_model_choice_table(const calib::AccelModelChoice& choice,
                                     std::string_view units) {
  const auto& trials = choice.trials;
  std::string out = fmt::format(
      "accelerometer model choice: leave-one-pose-out, each of {} poses predicted by the model "
      "fitted without it [{}]\n",
      trials.empty() ? 0 : trials.front().cv.residual.size(), units);
  out += fmt::format("  {:<12} {:>6}  {:>11}  {:>11}  {:>7}\n", "model", "params", "RMSE fit",
                     "RMSE held", "gain/se");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const auto& t = trials[i];
    if (!t.fit) {
      out += fmt::format("  {:<12} {:>6}  not fitted: {}\n", models::to_string(t.kind),
                         t.parameters, t.failure);
      continue;
    }
    out += fmt::format("  {:<12} {:>6}  {:>11.6g}  {:>11.6g}  {:>7}{}\n", models::to_string(t.kind),
                       t.parameters, t.fit->rmse_after, t.cv.rmse,
                       i == 0 ? std::string("-") : fmt::format("{:.2f}", t.t_vs_linear),
                       i == choice.chosen ? "  <- chosen" : "");
  }
  out += "  " + calib::describe(choice) + "\n";
  return out;
}

std::string gyro_model_choice_reason(const calib::GyroModelChoice& c) {
  const auto& base = c.trials.front();
  if (c.reason == calib::GyroChoiceReason::kNoneBetter)
    return fmt::format(
        "{}: no richer model predicts the held-out motions better by {:g} standard errors and "
        "{:g} %",
        base.name(), c.min_t, 100.0 * c.min_gain);
  const auto& t = c.trials[c.chosen];
  return fmt::format(
      "{} predicts the held-out motions better than {}: RMS {:.4f} vs {:.4f} deg, a gain of "
      "{:.1f} standard errors",
      t.name(), base.name(), t.rms_held_out_deg, base.rms_held_out_deg, t.t_vs_simplest);
}

std::string gyro_model_choice_table(const calib::GyroModelChoice& c) {
  std::string out = fmt::format(
      "gyroscope model choice: leave-one-motion-out, each of {} motions predicted by the fit "
      "made without it [deg]\n",
      c.compared_motions);
  out += fmt::format("  {:<26} {:>6}  {:>9}  {:>9}  {:>7}\n", "model", "params", "RMS fit",
                     "RMS held", "gain/se");
  for (std::size_t i = 0; i < c.trials.size(); ++i) {
    const auto& t = c.trials[i];
    if (!t.model) {
      out += fmt::format("  {:<26} {:>6}  not fitted: {}\n", t.name(), t.parameters, t.failure);
      continue;
    }
    out += fmt::format("  {:<26} {:>6}  {:>9.4f}  {:>9.4f}  {:>7}{}\n", t.name(), t.parameters,
                       t.rms_fit_deg, t.rms_held_out_deg,
                       i == 0 ? std::string("-") : fmt::format("{:.2f}", t.t_vs_simplest),
                       i == c.chosen ? "  <- chosen" : "");
  }
  out += "  " + gyro_model_choice_reason(c) + "\n";
  return out;
}

}  // namespace plumb::report
