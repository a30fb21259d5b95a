// A gyroscope fit of one problem: the start's figures, the motion fit (docs/gyro_fit.md), the
// model it gives and how well it predicts the motions.

#include <fmt/format.h>

#include <stdexcept>

#include "calib/gyro_motion_fit.hpp"
#include "calib/gyro_problem_data.hpp"
#include "calib/gyro_start.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

using detail::CandidateFit;
using detail::gyro_diagnostic;
using detail::Matrix9;
using detail::ModelOf;
using detail::Motion;
using detail::MotionFit;
using models::GyroModel;

// What the fits of one g-sensitivity share: the problem's rates for it, the options with the
// model's fields set, and where they start.
struct Setup {
  const GyroProblem::Data& d;
  const detail::GyroRates& rates;
  GyroCalibrationOptions options;
  ModelOf model_of;
  Matrix9 start;
  [[nodiscard]] bool corrected() const { return rates.correction.has_value(); }
  [[nodiscard]] const std::vector<Motion>& motions() const {
    return corrected() ? rates.motions : d.motions;
  }
};

// The g-sensitive model needs H (the still poses with gravity along every axis); a bias linear
// in temperature a temperature column and a span of it. Refused with the reason otherwise.
void refuse_unsupported(const GyroProblem::Data& d, const GyroCalibrationOptions& o) {
  const auto& pr = d.pose_rates;
  if (o.g_sensitive && !pr.determined)
    throw DataError(fmt::format(
        "the g-sensitive gyroscope model needs still poses with gravity along every axis "
        "({} poses, {}): hold each axis up and down at least once",
        d.poses, pr.poses < 5 ? "fewer than 5" : "gravity spans fewer than 3 axes"));
  if (!o.bias_temperature) return;
  if (!d.has_temp)
    throw about(d.source,
                DataError("a gyroscope bias that follows the temperature needs a temperature "
                          "column",
                          Remedy::kGiveTemperature));
  const auto& line = d.rates[o.g_sensitive ? 1 : 0].line;
  if (!line || line->span_c < o.min_temp_span_k)
    throw about(d.source,
                DataError(fmt::format(
                    "the still intervals span only {:.2f} K; a gyroscope bias that follows the "
                    "temperature needs {:g} K or more: start recording cold and let the sensor "
                    "warm up",
                    line ? line->span_c : 0.0, o.min_temp_span_k)));
}

Setup setup_of(const GyroProblem& problem, bool g_sensitive,
               const GyroCalibrationOptions& options) {
  const auto& d = problem.data();
  const auto& rates = d.rates[g_sensitive ? 1 : 0];
  GyroCalibrationOptions o = options;
  o.choose_model = false;
  o.g_sensitive = g_sensitive;
  refuse_unsupported(d, o);
  if (!rates.prepared || o.bias_temperature != d.bias_temperature)
    throw std::logic_error(
        fmt::format("the gyroscope problem of {} was built without the rates "
                    "of the {} model{}",
                    d.source, g_sensitive ? "g-sensitive" : "plain",
                    o.bias_temperature ? " with a bias that follows the "
                                         "temperature"
                                       : ""));
  const ModelOf model_of{o.output_units == GyroUnits::kDegPerSecond ? kDegPerRad : 1.0,
                         d.input_units, o.output_units};
  return {d, rates, o, model_of, rates.start ? *rates.start : d.start};
}

// A warning for every motion left out before the fit; refused with fewer than 4 usable.
void check_usable_motions(const std::vector<Motion>& motions, std::size_t poses,
                          Diagnostics& diagnostics) {
  for (const auto& m : motions)
    if (!m.info.used) diagnostics.push_back(detail::left_out_warning(m.info));
  if (detail::used_count(motions) < 4) {
    std::string why;
    for (const auto& m : motions)
      if (!m.info.used)
        why += fmt::format("; motion {} -> {} left out: {}", m.info.from_pose + 1,
                           m.info.to_pose + 1, left_out_reason(m.info));
    throw DataError(fmt::format(
        "only {} usable motions between {} still poses; need at least 4 (12 or more for a firm "
        "gyroscope fit): rotate the sensor between every pose, within the gyro's range{}",
        detail::used_count(motions), poses, why));
  }
}

// Sets out.initial (the scale-and-signs start) and returns the "before" model: the start, or
// the identity when the raw rates are in physical units.
GyroModel start_models(const ModelOf& model_of, const Matrix9& start, const Eigen::Vector3d& bias,
                       GyroCalibration& out) {
  out.initial = model_of(start, bias);
  GyroModel before = out.initial;
  out.before_model = BeforeModel::kScaleOnly;
  if (model_of.input_units != GyroUnits::kCounts) {
    const double f = gyro_factor(model_of.input_units, GyroUnits::kRadPerSecond);
    before = model_of(detail::scaled_signs(f, Eigen::Vector3d::Ones()), bias);
    out.before_model = BeforeModel::kIdentity;
  }
  return before;
}

// Excitation: how much the motions turn about each axis.
void warn_weak_excitation(const std::vector<Motion>& motions, const Matrix9& start,
                          const Eigen::Vector3d& bias, Diagnostics& diagnostics) {
  Eigen::Vector3d turned = Eigen::Vector3d::Zero();
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const Eigen::AngleAxisd turn(integrate_motion(m.data, matrix_of(start.data()), bias));
    turned += (turn.angle() * turn.axis()).cwiseAbs();
  }
  for (int k = 0; k < 3; ++k)
    if (turned[k] < 0.15 * turned.maxCoeff())
      diagnostics.push_back(gyro_diagnostic(
          DiagnosticCode::kWeaklyDetermined, Severity::kWarning,
          fmt::format("the motions turn little about the {} axis ({:.0f} deg in all, against "
                      "{:.0f} deg about the most turned axis): the gyroscope's {} column is weakly "
                      "determined; add rotations about {}",
                      "xyz"[k], turned[k] * kDegPerRad, turned.maxCoeff() * kDegPerRad, "xyz"[k],
                      "xyz"[k]),
          {{"axis", k},
           {"turned_deg", turned[k] * kDegPerRad},
           {"most_turned_deg", turned.maxCoeff() * kDegPerRad}}));
}

// The fitted model, with what was found outside the motion fit: the bias line's slope (and
// its bias sigma when the bias was not refined) and the g-sensitivity G = M·H.
void set_fitted_model(const MotionFit& fit, const Setup& s, const GyroCalibrationOptions& o,
                      GyroCalibration& out) {
  out.status = fit.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
  out.solver_message = fit.solver_message;
  if (!fit.M.allFinite())
    throw DataError("the gyroscope fit diverged; the motions do not determine it");
  out.model = s.model_of(fit.M, fit.b);
  out.bias_fitted = o.fit_bias;
  if (o.bias_temperature) {
    const auto& line = *s.rates.line;
    out.model.bias_temp = line.slope;
    out.model.reference_temp_c = line.ref_temp_c;
    out.bias_temp_sigma = line.slope_sigma;
    if (!o.fit_bias) out.sigma.head<3>() = line.bias_sigma;
  }
  if (s.corrected() && o.g_sensitive) {
    const auto& pr = s.d.pose_rates;
    out.model.g_sensitivity = out.model.matrix * pr.H;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        out.g_sensitivity_sigma(r, c) =
            out.model.matrix.row(r).cwiseAbs2().dot(pr.H_sigma.col(c).cwiseAbs2());
    out.g_sensitivity_sigma = out.g_sensitivity_sigma.cwiseSqrt();
  }
}

// The evidence on g-sensitivity, in output units (the scale is known now). F(9, 3n−12) beyond
// 10 is far past chance (its 99.9 % point is below 4 for 30 poses); flagged when g explains
// most of the spread, so the effect is worth modelling.
void report_pose_rates(const detail::PoseRateFit& pr, const GyroCalibrationOptions& o,
                       GyroCalibration& out) {
  const auto p = detail::pose_rate_evidence(pr, out.model.matrix.diagonal().cwiseAbs().mean());
  out.pose_rates = p;
  if (!o.g_sensitive && pr.determined && p.f_statistic > 10 &&
      p.spread_linear < 0.5 * p.spread_constant)
    out.diagnostics.push_back(gyro_diagnostic(
        DiagnosticCode::kGyroBias, Severity::kWarning,
        fmt::format("the gyroscope's still-pose means vary with orientation ({:.3g} {} RMS across "
                    "{} poses, {:.3g} {} once a g-sensitivity is taken out): the gyro looks "
                    "g-sensitive; the g-sensitive model takes it out",
                    p.spread_constant, to_string(o.output_units), p.poses, p.spread_linear,
                    to_string(o.output_units)),
        {{"spread_constant", p.spread_constant},
         {"poses", static_cast<double>(p.poses)},
         {"spread_linear", p.spread_linear},
         {"f_statistic", p.f_statistic}}));
}

// Every motion's gravity-prediction error before (the "before" model on the rates as read,
// `as_read`) and after and its rotation into out.motions, and the RMS errors over the used
// motions.
void score_motions(const std::vector<Motion>& as_read, const GyroModel& before,
                   const std::vector<Motion>& motions, GyroCalibration& out) {
  std::vector<double> before_err, after_err;
  const Eigen::Matrix3d M = detail::rad_matrix(out.model);
  for (std::size_t i = 0; i < motions.size(); ++i) {
    MotionResidual info = motions[i].info;
    const auto& m = motions[i];
    info.residual_before_deg = detail::predict_error_deg(as_read[i], before);
    const Eigen::Quaterniond q = integrate_motion(m.data, M, out.model.bias);
    info.residual_after_deg = detail::angle_deg(q.conjugate() * m.g_from, m.g_to);
    info.rotation_deg = Eigen::AngleAxisd(q).angle() * kDegPerRad;
    if (info.used) {
      before_err.push_back(info.residual_before_deg);
      after_err.push_back(info.residual_after_deg);
    }
    out.motions.push_back(info);
  }
  out.motions_used = after_err.size();
  out.rms_before_deg = rms(before_err);
  out.rms_after_deg = rms(after_err);
}

// A fit that did not converge, or one on few motions, is warned about.
void warn_weak_fit(GyroCalibration& out) {
  if (out.status != FitStatus::kConverged)
    out.diagnostics.push_back(
        gyro_diagnostic(DiagnosticCode::kNoConvergence, Severity::kWarning,
                        "the gyroscope fit did not converge: " + out.solver_message,
                        {{"iterations", out.iterations}}));
  if (out.motions_used < 12)
    out.diagnostics.push_back(gyro_diagnostic(
        DiagnosticCode::kWeaklyDetermined, Severity::kWarning,
        fmt::format("only {} motions for 9 parameters; 20 or more rotations about varied axes "
                    "are better",
                    out.motions_used),
        {{"motions", static_cast<double>(out.motions_used)}}));
}

// Where a fit ended, for the fit that refines its bias from there: its matrix, and its motions
// as they were before it left any out, each with the Jacobian it last evaluated.
struct FitEnd {
  Matrix9 M;
  std::vector<Motion> motions;
};

// One candidate: the bias held or refined (from `from`, the held fit's end, when given; else
// from the start). `end`, when given, is set to where this fit ended.
CandidateFit fit_one(const Setup& s, bool fit_bias, const FitEnd* from, bool held_out, int threads,
                     FitEnd* end) {
  GyroCalibrationOptions o = s.options;
  o.fit_bias = fit_bias;
  CandidateFit c;
  GyroCalibration& out = c.calibration;
  if (s.d.units_assumed)
    out.diagnostics.push_back(
        gyro_diagnostic(DiagnosticCode::kUnitsNotStated, Severity::kNote,
                        "gyroscope units: treated as counts (scale found from the data)"));
  std::vector<Motion> motions = from ? from->motions : s.motions();
  check_usable_motions(motions, s.d.poses, out.diagnostics);
  std::vector<Motion> as_made = end ? motions : std::vector<Motion>{};
  const auto& bias = s.rates.bias;
  const GyroModel before = start_models(s.model_of, s.start, bias.value, out);
  warn_weak_excitation(motions, s.start, bias.value, out.diagnostics);
  // Levenberg–Marquardt, then once more without outlying motions.
  MotionFit fit(motions, o, bias.sigma, s.model_of.unit, from ? from->M : s.start, bias.value,
                threads);
  fit.solve(out);
  if (detail::drop_outlying_motions(motions, fit.residuals, o, out.diagnostics) > 0) fit.solve(out);
  set_fitted_model(fit, s, o, out);
  report_pose_rates(s.d.pose_rates, o, out);
  score_motions(s.d.motions, before, motions, out);
  if (held_out) c.held_out_deg = detail::held_out_errors(motions, fit, s.model_of);
  warn_weak_fit(out);
  if (s.rates.line) out.bias_vs_temperature = *s.rates.line;
  if (end) {
    for (std::size_t i = 0; i < motions.size(); ++i) as_made[i].jacobian = motions[i].jacobian;
    *end = FitEnd{fit.M, std::move(as_made)};
  }
  return c;
}

}  // namespace

std::vector<CandidateFit> detail::fit_candidates(const GyroProblem& problem,
                                                 const CandidateRequest& request,
                                                 const GyroCalibrationOptions& options) {
  std::vector<CandidateFit> out;
  std::optional<Setup> s;
  try {
    s.emplace(setup_of(problem, request.g_sensitive, options));
  } catch (const DataError&) {
    for (int k = (request.held ? 1 : 0) + (request.fitted ? 1 : 0); k > 0; --k)
      out.push_back({{}, {}, std::current_exception()});
    return out;
  }
  // The fitted bias is refined from where the held one's fit ended: a held fit is made for it
  // even when only the fitted one is asked for.
  FitEnd held_end;
  bool have_end = false;
  if (request.held || request.fitted) {
    try {
      CandidateFit held = fit_one(*s, false, nullptr, request.held && request.held_out,
                                  request.solver_threads, request.fitted ? &held_end : nullptr);
      have_end = request.fitted;
      if (request.held) out.push_back(std::move(held));
    } catch (...) {
      if (request.held) out.push_back({{}, {}, std::current_exception()});
    }
  }
  if (!request.fitted) return out;
  try {
    out.push_back(fit_one(*s, true, have_end ? &held_end : nullptr, request.held_out,
                          request.solver_threads, nullptr));
  } catch (...) {
    out.push_back({{}, {}, std::current_exception()});
  }
  return out;
}

GyroCalibration fit_gyro(const GyroProblem& problem, const GyroModelSpec& spec,
                         const GyroCalibrationOptions& options) {
  GyroCalibrationOptions o = options;
  o.bias_temperature = spec.bias_temperature;
  detail::CandidateRequest request;
  request.g_sensitive = spec.g_sensitive;
  request.held = !spec.fit_bias;
  request.fitted = spec.fit_bias;
  request.solver_threads = std::max(1, options.num_threads);
  auto fits = detail::fit_candidates(problem, request, o);
  if (fits.back().error) std::rethrow_exception(fits.back().error);
  return std::move(fits.back().calibration);
}

}  // namespace plumb::calib
