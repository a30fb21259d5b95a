#include "plumb/calib/accel_calibrator.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <future>

#include "calib/accel_data_detail.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/detect/poses.hpp"

namespace plumb::calib {

bool AccelCalibrationOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!detector.IsValid(error)) return false;
  if (threshold_factor && !(*threshold_factor > 0 && std::isfinite(*threshold_factor)))
    return bad("the still threshold must be a positive factor");
  if (sweep_factors.empty()) return bad("the threshold sweep needs at least one factor");
  if (!(weak_sigma_ratio > 1)) return bad("weak_sigma_ratio must exceed 1");
  for (double f : sweep_factors)
    if (!(f > 0 && std::isfinite(f))) return bad("the threshold sweep's factors must be positive");
  if (!(merge_angle_deg >= 0 && merge_angle_deg < 90))
    return bad("merge_angle_deg must be in [0, 90)");
  if (output_units == AccelUnits::kCounts) return bad("the output units must be g or m/s^2");
  if (!(gravity >= 0 && std::isfinite(gravity))) return bad("|g| must be positive (0: default)");
  if (!(temperature_piece_s > 0)) return bad("temperature_piece_s must be positive");
  if (!quasi_static.IsValid(error)) return false;
  if (!fit.IsValid(error)) return false;
  return !choose_model || choice.IsValid(error);
}

AccelUnits detect_accel_units(double norm) {
  if (norm > 0.5 && norm < 2.0) return AccelUnits::kG;
  if (norm > 5.0 && norm < 20.0) return AccelUnits::kMetersPerSecond2;
  return AccelUnits::kCounts;
}

AccelCalibration accel_with_known_model(const io::ImuLog& log, const models::AccelModel& model,
                                        const detect::StaticDetectorOptions& detector_options,
                                        double threshold_factor, double merge_angle_deg) {
  if (!log.has_accel()) throw InputError(fmt::format("{}: no accelerometer columns", log.source));
  AccelCalibration out;
  detect::PoseDetectionOptions po;
  po.detector = detector_options;
  po.threshold_factor = threshold_factor;
  po.merge_angle_deg = merge_angle_deg;
  auto found = detect::detect_poses(log, po);
  out.still_start = found.still_start;
  out.threshold_factor = threshold_factor;
  out.poses = std::move(found.poses);
  out.fit.model = model;
  out.fit.status = FitStatus::kGiven;
  out.fit.gravity = model.output_units == AccelUnits::kMetersPerSecond2 ? kStandardGravity : 1.0;
  std::vector<double> r;
  for (const auto& p : out.poses)
    r.push_back(model.apply(p.accel_mean_raw, p.temp_mean_c).norm() - out.fit.gravity);
  out.fit.residual_after = r;
  out.fit.rmse_after = rms(r);
  detail::add_note(
      out, DiagnosticCode::kModelGiven,
      fmt::format("accelerometer: the given model, {} poses at {:g} x the still "
                  "start's variance",
                  out.poses.size(), threshold_factor),
      {{"poses", static_cast<double>(out.poses.size())}, {"threshold_factor", threshold_factor}});
  return out;
}

namespace {

// The pose that holds the still start, cut by time into pieces of about `piece_s` (at most
// 12), each marked piece_of that pose: its warm-up drift is what the temperature model
// needs. The other poses are kept whole.
std::vector<detect::StillPose> cut_still_start(const io::ImuLog& log,
                                               const std::vector<detect::StillPose>& poses,
                                               const detect::StillStart& start, double piece_s) {
  std::vector<detect::StillPose> out;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto& pose = poses[i];
    const std::size_t lo = std::max(pose.range.begin, start.range.begin);
    const std::size_t hi = std::min(pose.range.end, start.range.end);
    const bool is_start = hi > lo && 2 * (hi - lo) > start.range.size();
    const double length = std::max(piece_s, pose.duration_s() / 12.0);
    const int pieces = static_cast<int>(std::floor(pose.duration_s() / length));
    if (!is_start || pieces < 2) {
      out.push_back(pose);
      continue;
    }
    std::vector<detect::SampleRange> ranges;
    for (const auto& part : pose.parts) {
      const double part_s = log.t_s[part.end - 1] - log.t_s[part.begin];
      const auto cuts = static_cast<std::size_t>(std::max(1.0, std::floor(part_s / length)));
      for (std::size_t c = 0; c < cuts; ++c)
        ranges.push_back(
            {part.begin + part.size() * c / cuts, part.begin + part.size() * (c + 1) / cuts});
    }
    for (auto piece : detect::summarize_poses(log, ranges, 0.0)) {
      piece.piece_of = static_cast<int>(i);
      out.push_back(std::move(piece));
    }
  }
  return out;
}

// Poses flattened against the accelerometer's range read a wrong |a|: left out, counted.
// Returns the note on them (empty when none were).
std::string drop_saturated(const io::ImuLog& log, const detect::AccelExtremes& extremes,
                           std::vector<detect::StillPose>& poses) {
  std::string note;
  std::size_t dropped = 0;
  for (auto it = poses.begin(); it != poses.end();) {
    const unsigned axes = detect::saturated_axes(log, *it, extremes);
    if (axes == 0) {
      ++it;
      continue;
    }
    if (dropped++ == 0) {
      const int k = (axes & 1u) ? 0 : (axes & 2u) ? 1 : 2;
      const Eigen::Vector3d mean = it->accel_mean_raw;
      note = fmt::format("pose at {:.1f}-{:.1f} s reads {} pinned at {:g}", it->t_begin_s,
                         it->t_end_s, "xyz"[k], mean[k]);
    }
    it = poses.erase(it);
  }
  return dropped == 0 ? std::string()
                      : fmt::format(
                            "{} saturated poses left out (first: {}): the sensor's "
                            "range was hit; record with a wider range",
                            dropped, note);
}

// Poses whose samples turn (their mean shorter than the samples, the spread slow: a hand
// still moving, or a slow tumble read as quiet) would pull the fit off |g|: left out, counted.
// Returns the note on them (empty when none were).
std::string drop_moving(const io::ImuLog& log, std::vector<detect::StillPose>& poses) {
  std::string first;
  std::size_t dropped = 0;
  for (auto it = poses.begin(); it != poses.end();) {
    double shortfall = 0.0;
    for (const auto& part : it->parts) {
      const detect::Stillness s = detect::stillness(log.accel_raw, part);
      if (s.moving()) shortfall = std::max(shortfall, s.shortfall);
    }
    if (shortfall == 0.0) {
      ++it;
      continue;
    }
    if (dropped++ == 0)
      first = fmt::format("{:.1f}-{:.1f} s, its mean {:.2g} % shorter than its samples",
                          it->t_begin_s, it->t_end_s, 100.0 * shortfall);
    it = poses.erase(it);
  }
  return dropped == 0 ? std::string()
                      : fmt::format("{} moving poses left out (first: {}): hold each pose still",
                                    dropped, first);
}

// The threshold sweep's outcome: the poses and linear fit of every factor tried, and the best.
struct Sweep {
  std::optional<std::size_t> best;
  std::vector<std::string> saturation;  // the saturated poses' note, per factor
  std::vector<std::vector<detect::StillPose>> poses;
  std::vector<AccelFitSummary> fits;
  std::string last_failure;
};

// The poses and linear fit at one threshold factor into slot k of `sw`; the trial's row.
ThresholdTrial threshold_trial(const io::ImuLog& log, const detect::StaticDetector& detector,
                               const detect::StillStart& still_start,
                               const detect::AccelExtremes& extremes, double factor,
                               const AccelFitOptions& fit, double merge_angle_deg, Sweep& sw,
                               std::size_t k) {
  ThresholdTrial t;
  t.factor = factor;
  sw.poses[k] =
      detect::summarize_poses(log, detector.intervals(still_start, factor), merge_angle_deg);
  sw.saturation[k] = drop_saturated(log, extremes, sw.poses[k]);
  const std::string moving = drop_moving(log, sw.poses[k]);
  if (!moving.empty()) sw.saturation[k] += (sw.saturation[k].empty() ? "" : "; ") + moving;
  t.poses = sw.poses[k].size();
  try {
    AccelFitOptions fit9 = fit;
    fit9.model = models::AccelModelKind::kLinear;
    sw.fits[k] = fit_accel(sw.poses[k], fit9);
    t.status = sw.fits[k].status;
    t.rmse_after = sw.fits[k].rmse_after;
    const double dof = static_cast<double>(t.poses) - 9.0;
    double ss = 0;
    for (double r : sw.fits[k].residual_after) ss += r * r;
    t.sigma_hat = dof > 0 ? std::sqrt(ss / dof) : std::numeric_limits<double>::infinity();
  } catch (const DataError& e) {
    t.status = FitStatus::kRefused;
    t.failure = e.what();
    if (!sw.saturation[k].empty()) t.failure += "; " + sw.saturation[k];
  }
  return t;
}

// Poses and a linear fit at every threshold factor (a row of out.sweep each); the best has the
// lowest residual per pose, corrected for the pose count (ThresholdTrial::sigma_hat). The
// factors are independent: two threads share them out.
Sweep sweep_thresholds(const io::ImuLog& log, const detect::StaticDetector& detector,
                       const std::vector<double>& factors, const AccelFitOptions& fit,
                       double merge_angle_deg, AccelCalibration& out) {
  const detect::AccelExtremes extremes = detect::accel_extremes(log);
  Sweep sw;
  sw.saturation.resize(factors.size());
  sw.poses.resize(factors.size());
  sw.fits.resize(factors.size());
  std::vector<ThresholdTrial> trials(factors.size());
  // Each thread takes the next factor not yet taken: the trials' costs differ, and another
  // thread (the white noise's) may hold a core for a while.
  std::atomic<std::size_t> next{0};
  auto run = [&] {
    for (std::size_t k; (k = next++) < factors.size();)
      trials[k] = threshold_trial(log, detector, out.still_start, extremes, factors[k], fit,
                                  merge_angle_deg, sw, k);
  };
  auto other = std::async(std::launch::async, run);
  run();
  other.get();
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const ThresholdTrial& t = trials[k];
    if (!t.failure.empty())
      sw.last_failure = t.failure;
    else if (!sw.best || t.sigma_hat < out.sweep[*sw.best].sigma_hat)
      sw.best = k;
    out.sweep.push_back(t);
  }
  return sw;
}

// The model: linear as fitted in the sweep, an extended one refitted, or the choice among
// them, on out.poses (the still start cut into pieces when a temperature model is wanted).
// Sets out.fit, its cross-validation and out.model_choice.
void fit_model(const io::ImuLog& log, const AccelCalibrationOptions& options,
               const AccelFitOptions& fit, AccelCalibration& out) {
  const bool temperature_wanted =
      options.choose_model ? log.has_temp() && std::count(options.choice.candidates.begin(),
                                                          options.choice.candidates.end(),
                                                          models::AccelModelKind::kTemperature)
                           : fit.model == models::AccelModelKind::kTemperature;
  const std::vector<detect::StillPose> fit_poses =
      temperature_wanted && log.has_temp()
          ? cut_still_start(log, out.poses, out.still_start, options.temperature_piece_s)
          : out.poses;
  if (fit_poses.size() != out.poses.size())
    detail::add_note(
        out, DiagnosticCode::kOther,
        fmt::format("accelerometer: the still start cut into {} pieces of about "
                    "{:g} s for the temperature model",
                    fit_poses.size() + 1 - out.poses.size(), options.temperature_piece_s));
  try {
    if (options.choose_model) {
      out.model_choice = choose_accel_model(fit_poses, fit, options.choice);
      auto& chosen = out.model_choice->trials[out.model_choice->chosen];
      out.fit = *chosen.fit;
      out.cross_validation = chosen.cv;
    } else {
      if (fit.model != models::AccelModelKind::kLinear || fit_poses.size() != out.poses.size())
        out.fit = fit_accel(fit_poses, fit);
      out.cross_validation = cross_validate_accel(fit_poses, fit, out.fit);
    }
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
  out.fit.rmse_held_out = out.cross_validation.rmse;
  if (fit_poses.size() != out.poses.size()) score_poses(out.fit, out.poses);
}

// Never worse than raw: a calibration that does not fit the poses better than the raw
// readings, or does not predict held-out poses better, is refused, not written.
void refuse_unless_better(const io::ImuLog& log, const AccelFitSummary& fit) {
  const bool held_out_worse =
      std::isfinite(fit.rmse_held_out) && !(fit.rmse_held_out < fit.rmse_before);
  if (fit.rmse_after < fit.rmse_before && !held_out_worse) return;
  throw DataError(fmt::format(
      "{}: the accelerometer calibration would not be better than the raw readings: |a| - g "
      "RMSE {:.4g} raw ({}), {:.4g} calibrated, {:.4g} on held-out poses; the poses' scatter "
      "is what limits it (hold each pose still, in more orientations), or the sensor needs no "
      "calibration",
      log.source, fit.rmse_before, to_string(fit.before_model), fit.rmse_after, fit.rmse_held_out));
}

}  // namespace

AccelCalibration calibrate_accel(const io::ImuLog& log, const AccelCalibrationOptions& options) {
  require_valid(options, "accelerometer options");
  if (!log.has_accel()) throw InputError(fmt::format("{}: no accelerometer columns", log.source));
  if (options.data != AccelData::kPoses) return detail::calibrate_accel_with_motion(log, options);
  return detail::calibrate_accel_from_poses(log, options);
}

std::string describe(const AccelDataChoice& c, std::string_view units) {
  const std::string figures = fmt::format(
      "held-out RMSE over the {} still poses {:.4g} {} with the motion vs {:.4g} {} without "
      "(gain {:.1f} standard errors)",
      c.poses_compared, c.rmse_with_motion, units, c.rmse_without_motion, units, c.gain_t);
  switch (c.reason) {
    case AccelDataReason::kStillPoses:
      return "still poses";
    case AccelDataReason::kAsked:
      return c.poses_compared > 0 ? figures : "asked for: the quasi-static samples of the motion";
    case AccelDataReason::kExtendedModelKept:
      return "the motion is fitted with the linear model only; the model asked for kept";
    case AccelDataReason::kNoUsablePoses:
      return "no usable still poses: " + c.detail;
    case AccelDataReason::kMotionAddsNothing:
      return "the motion adds nothing: " + c.detail;
    case AccelDataReason::kMotionPredictsBetter:
      return figures;
    case AccelDataReason::kMotionNotBetter:
      return "the motion does not predict the still poses better: " + figures;
    case AccelDataReason::kMotionDeterminesWeak:
      return fmt::format(
          "the poses leave {} weakly determined (noise amplified up to {:.3g}x); with the "
          "motion their sigma is {:.1f}x smaller or more (amplified up to {:.3g}x), and it "
          "predicts the held-out poses no worse: {}",
          fmt::join(c.weak_parameters, ", "), c.amplification_without_motion, c.weak_sigma_ratio,
          c.amplification_with_motion, figures);
  }
  return {};
}

namespace detail {

void add_note(AccelCalibration& out, DiagnosticCode code, std::string message,
              std::vector<std::pair<std::string, double>> values) {
  out.diagnostics.push_back(
      {code, Severity::kNote, Sensor::kAccel, std::move(message), std::move(values)});
}

AccelFitOptions fit_options(const io::ImuLog& log, const AccelCalibrationOptions& options,
                            const std::function<double()>& reference_norm,
                            std::string_view reference, AccelCalibration& out) {
  AccelFitOptions fit = options.fit;
  if (options.input_units) {
    fit.input_units = *options.input_units;
  } else if (log.accel_units) {
    fit.input_units = *log.accel_units;
  } else {
    const double norm = reference_norm();
    fit.input_units = detect_accel_units(norm);
    add_note(out, DiagnosticCode::kUnitsDetected,
             fmt::format("accelerometer units: {} ({} |a| = {:.6g})", to_string(fit.input_units),
                         reference, norm),
             {{"norm", norm}});
  }
  fit.output_units = options.output_units                     ? *options.output_units
                     : fit.input_units == AccelUnits::kCounts ? AccelUnits::kG
                                                              : fit.input_units;
  fit.gravity = options.gravity;
  return fit;
}

AccelCalibration calibrate_accel_from_poses(const io::ImuLog& log,
                                            const AccelCalibrationOptions& options) {
  AccelCalibration out;
  detect::StaticDetector detector(log, options.detector);
  out.still_start = detector.still_start();
  if (out.still_start.rule == detect::StillRule::kQuietestWindows)
    add_note(out, DiagnosticCode::kStillStart, "accelerometer: " + out.still_start.description);
  const AccelFitOptions fit = fit_options(
      log, options,
      [&] {
        return detect::summarize_poses(log, {out.still_start.range}).front().accel_mean_raw.norm();
      },
      "the still start reads", out);

  std::vector<double> factors;
  if (options.threshold_factor)
    factors = {*options.threshold_factor};
  else
    factors = options.sweep_factors;
  PLUMB_ENSURE(!factors.empty(), "no threshold factors to try");

  Sweep sweep = sweep_thresholds(log, detector, factors, fit, options.merge_angle_deg, out);
  if (!sweep.best) throw about(log.source, DataError(sweep.last_failure));
  const std::size_t best = *sweep.best;
  out.threshold_factor = factors[best];
  out.threshold_auto = !options.threshold_factor;
  out.poses = std::move(sweep.poses[best]);
  out.fit = std::move(sweep.fits[best]);

  fit_model(log, options, fit, out);
  if (!sweep.saturation[best].empty())
    out.fit.diagnostics.push_back({DiagnosticCode::kSaturation,
                                   Severity::kWarning,
                                   Sensor::kAccel,
                                   sweep.saturation[best],
                                   {}});
  refuse_unless_better(log, out.fit);
  return out;
}

}  // namespace detail

}  // namespace plumb::calib
