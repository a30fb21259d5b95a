// Which data the accelerometer fit uses (AccelCalibrationOptions::data): the still poses,
// the quasi-static samples of the motion, or both; the auto rule in docs/accel_tumble.md.

#include <fmt/format.h>

#include <cmath>
#include <future>
#include <limits>
#include <optional>

#include "calib/accel_data_detail.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/detect/turn_cut.hpp"

namespace plumb::calib::detail {
namespace {

std::vector<detect::StillPose> joined(const std::vector<detect::StillPose>& a,
                                      const std::vector<detect::StillPose>& b) {
  std::vector<detect::StillPose> all = a;
  all.insert(all.end(), b.begin(), b.end());
  return all;
}

// The fit's options for a log without a still start: units detected, if need be, from the
// median |a| of the quasi-static windows; linear.
AccelFitOptions tumble_fit_options(const io::ImuLog& log, const AccelCalibrationOptions& options,
                                   const std::vector<detect::StillPose>& windows,
                                   AccelCalibration& out) {
  auto median_norm = [&windows] {
    std::vector<double> norms;
    for (const auto& w : windows) norms.push_back(w.accel_mean_raw.norm());
    return median(norms);
  };
  AccelFitOptions fit =
      fit_options(log, options, median_norm, "the quasi-static windows read a median", out);
  fit.model = models::AccelModelKind::kLinear;
  return fit;
}

std::string motion_note(const QuasiStaticSummary& q, std::string_view units) {
  return fmt::format(
      "{} of {} windows quasi-static, {} rejected; unexplained scatter {:.3g} {}, correlation "
      "x{:.2f}, {}; RMSE of |a| - g over them {:.6g} -> {:.6g} {}",
      q.quasi_static, q.windows, q.rejected, q.motion_sigma, units, q.correlation,
      weight_cap_text(q), q.rmse_before, q.rmse_after, units);
}

// The whole log's quasi-static windows alone (no still start, no poses).
AccelCalibration tumble_only(const io::ImuLog& log, const AccelCalibrationOptions& options,
                             AccelDataChoice choice) {
  AccelCalibration out;
  auto windows = find_quasi_static(log, {}, options.quasi_static, out.quasi_static_summary);
  const AccelFitOptions fo = tumble_fit_options(log, options, windows, out);
  out.fit = fit_with_quasi_static({}, std::move(windows), fo, options.quasi_static,
                                  out.quasi_static, out.quasi_static_summary);
  const auto& q = out.quasi_static_summary;
  if (!(q.rmse_after < q.rmse_before))  // never worse than raw
    throw DataError(fmt::format(
        "{}: the accelerometer calibration from the tumble would not be better than the raw "
        "readings: |a| - g RMSE over its {} quasi-static windows {:.4g} raw, {:.4g} calibrated",
        log.source, q.quasi_static - q.rejected, q.rmse_before, q.rmse_after));
  out.data = AccelData::kTumble;
  out.data_choice = std::move(choice);
  const std::string_view units = to_string(out.fit.model.output_units);
  add_note(out, DiagnosticCode::kDataChoice,
           fmt::format("accelerometer data: tumble ({}); {}", describe(out.data_choice, units),
                       motion_note(out.quasi_static_summary, units)));
  if (options.fit.model != models::AccelModelKind::kLinear || options.choose_model)
    add_note(out, DiagnosticCode::kTumbleModel,
             "accelerometer: a tumble is fitted with the linear model only");
  return out;
}

// The figures a data note quotes: the held-out comparison's, when one was made.
std::vector<std::pair<std::string, double>> compared_figures(const AccelDataChoice& c) {
  if (c.poses_compared == 0) return {};
  std::vector<std::pair<std::string, double>> v = {{"poses", static_cast<double>(c.poses_compared)},
                                                   {"rmse_with_motion", c.rmse_with_motion},
                                                   {"rmse_without_motion", c.rmse_without_motion},
                                                   {"gain_t", c.gain_t}};
  if (std::isfinite(c.weak_sigma_ratio))
    v.insert(v.end(), {{"weak_sigma_ratio", c.weak_sigma_ratio},
                       {"amplification_without_motion", c.amplification_without_motion},
                       {"amplification_with_motion", c.amplification_with_motion}});
  return v;
}

// The held-out residuals of the still poses under a linear fit of them alone.
AccelCrossValidation poses_only_cv(const AccelCalibration& cal, const AccelFitOptions& fo) {
  if (cal.fit.model.kind == models::AccelModelKind::kLinear &&
      cal.cross_validation.residual.size() == cal.poses.size())
    return cal.cross_validation;
  const AccelFitSummary lin = fit_accel(cal.poses, fo);
  return cross_validate_accel(cal.poses, fo, lin);
}

struct BothTrial {
  AccelFitSummary fit;
  AccelCrossValidation cv;
  std::vector<detect::StillPose> kept;
  QuasiStaticSummary summary;
};

// The still poses of `cal` joined by the motion's quasi-static windows, cross-validated
// over the still poses.
BothTrial fit_both(const io::ImuLog& log, const AccelCalibrationOptions& options,
                   const AccelCalibration& cal, const AccelFitOptions& fo,
                   const Eigen::Vector3d& white_noise) {
  BothTrial t;
  std::vector<detect::SampleRange> still;
  for (const auto& p : cal.poses) still.push_back(p.range);
  auto windows = find_quasi_static(log, still, options.quasi_static, t.summary, white_noise);
  t.fit = fit_with_quasi_static(cal.poses, std::move(windows), fo, options.quasi_static, t.kept,
                                t.summary);
  t.cv = cross_validate_accel(joined(cal.poses, t.kept), fo, t.fit);
  t.fit.rmse_held_out = t.cv.rmse;
  score_poses(t.fit, cal.poses);  // residuals and RMSEs over the still poses
  return t;
}

AccelFitOptions linear_options(const AccelCalibration& cal, const AccelCalibrationOptions& o) {
  AccelFitOptions fo = o.fit;
  fo.input_units = cal.fit.model.input_units;
  fo.output_units = cal.fit.model.output_units;
  fo.gravity = o.gravity;
  fo.model = models::AccelModelKind::kLinear;
  return fo;
}

// An extended model, or the choice among them: the motion's windows are fitted linear only.
bool extended_asked(const AccelCalibrationOptions& o) {
  return o.choose_model || o.fit.model != models::AccelModelKind::kLinear;
}

// The "still" poses that turned during their hold (their spread many times the white noise:
// the slow tails of the turns into and out of a hold, or a slow tumble the detector took for
// poses) are trimmed to their still core of at least half a second; what has none is left to
// the motion. The rest is refitted (noted). Returns false when too few still poses remain.
bool drop_moving_poses(const io::ImuLog& log, const AccelCalibrationOptions& options,
                       const AccelFitOptions& fo, double noise, AccelCalibration& cal) {
  // Noiseless input (a simulation): nothing to judge the spread by.
  if (!(noise > 0) || cal.poses.empty() ||
      !(noise > 1e-18 * cal.poses.front().accel_mean_raw.squaredNorm()))
    return true;
  const double limit = options.quasi_static.max_pose_spread * noise;
  const auto min_len = static_cast<std::size_t>(std::ceil(0.5 * log.rate_hz));
  const auto step = static_cast<std::size_t>(std::ceil(0.02 * log.rate_hz));
  std::vector<detect::StillPose> still;
  std::size_t trimmed = 0;
  for (const auto& p : cal.poses) {
    if (p.accel_cov_raw.trace() <= limit) {
      still.push_back(p);
      continue;
    }
    if (p.parts.size() != 1) continue;
    const auto core = detect::still_core(log.accel_raw, p.range, limit, min_len, step);
    if (!core) continue;
    still.push_back(detect::summarize_poses(log, {*core}).front());
    ++trimmed;
  }
  const std::size_t moving = cal.poses.size() - still.size();
  if (moving + trimmed == 0) return true;
  std::string note = fmt::format(
      "{} of the {} still poses turned during their hold (spread over {:g} x the white noise)",
      moving + trimmed, cal.poses.size(), options.quasi_static.max_pose_spread);
  if (trimmed > 0) note += fmt::format("; {} trimmed to their still part", trimmed);
  if (moving > 0) note += fmt::format("; {} left to the motion", moving);
  if (still.size() < fo.min_poses) {
    cal.data_choice.detail = note;
    return false;
  }
  try {
    cal.fit = fit_accel(still, fo);
  } catch (const DataError& e) {
    cal.data_choice.detail = note + "; the rest: " + e.what();
    return false;
  }
  cal.poses = std::move(still);
  cal.cross_validation = cross_validate_accel(cal.poses, fo, cal.fit);
  cal.fit.rmse_held_out = cal.cross_validation.rmse;
  cal.model_choice.reset();
  add_note(cal, DiagnosticCode::kDataChoice, "accelerometer: " + note,
           {{"moving", static_cast<double>(moving)}, {"trimmed", static_cast<double>(trimmed)}});
  return true;
}

// A held-out comparison cannot see a direction no held-out pose lies in: when the poses leave
// parameters weakly determined, the motion is judged by what it determines there. True when
// the joined fit is no longer weak, shrinks every weak parameter's sigma by
// options.weak_sigma_ratio or more, and predicts the held-out poses no worse (its gain's t
// above −min_t); records the figures in `c`.
bool determines_weak(const AccelFitSummary& poses, const AccelFitSummary& both,
                     const AccelFitOptions& fo, const AccelCalibrationOptions& options,
                     AccelDataChoice& c) {
  const bool amplified = poses.worst_amplification > fo.warn_amplification;
  if (!amplified && poses.missing_orientations.empty()) return false;
  // The weak parameters: amplified beyond the warning, or (a set weak for the orientations
  // it lacks) those within a factor 2 of the worst.
  const double weak_from = amplified ? fo.warn_amplification : 0.5 * poses.worst_amplification;
  double ratio = std::numeric_limits<double>::infinity();
  c.weak_parameters.clear();
  for (int k = 0; k < models::AccelModel::kNumParams; ++k)
    if (poses.amplification[k] > weak_from) {
      c.weak_parameters.emplace_back(accel_param_name(k));
      ratio = std::min(ratio, both.sigma[k] > 0 ? poses.sigma[k] / both.sigma[k] : 0.0);
    }
  if (!std::isfinite(ratio)) return false;
  c.weak_sigma_ratio = ratio;
  c.amplification_without_motion = poses.worst_amplification;
  c.amplification_with_motion = both.worst_amplification;
  return both.worst_amplification <= fo.warn_amplification && ratio >= options.weak_sigma_ratio &&
         c.gain_t > -options.choice.min_t;
}

// Poses, or both when the motion helps predict the held-out poses or determines what the
// poses leave weak (always with kBoth).
// `white_noise_of` gives accel_white_noise(log); not valid when the motion is not looked at.
AccelCalibration add_motion(const io::ImuLog& log, const AccelCalibrationOptions& options,
                            AccelCalibration cal, std::future<Eigen::Vector3d> white_noise_of) {
  const AccelFitOptions fo = linear_options(cal, options);
  const std::string units(to_string(cal.fit.model.output_units));
  auto keep_poses = [&](AccelDataReason reason) {
    cal.data = AccelData::kPoses;
    cal.data_choice.reason = reason;
    add_note(cal, DiagnosticCode::kDataChoice,
             fmt::format("accelerometer data: poses ({})", describe(cal.data_choice, units)),
             compared_figures(cal.data_choice));
    return cal;
  };
  if (!white_noise_of.valid()) return keep_poses(AccelDataReason::kExtendedModelKept);
  const Eigen::Vector3d white_noise = white_noise_of.get();
  if (!drop_moving_poses(log, options, fo, white_noise.sum(), cal)) {
    if (options.data == AccelData::kBoth) throw DataError(cal.data_choice.detail);
    return tumble_only(log, options, {AccelDataReason::kNoUsablePoses, cal.data_choice.detail});
  }
  std::optional<BothTrial> both;
  try {
    both = fit_both(log, options, cal, fo, white_noise);
  } catch (const DataError& e) {
    if (options.data == AccelData::kBoth) throw;
    cal.data_choice.detail = e.what();
    return keep_poses(AccelDataReason::kMotionAddsNothing);
  }
  const AccelCrossValidation alone = poses_only_cv(cal, fo);
  AccelDataChoice& c = cal.data_choice;
  c.poses_compared = cal.poses.size();
  c.rmse_with_motion = both->cv.rmse;
  c.rmse_without_motion = alone.rmse;
  c.gain_t = paired_gain_t(alone.residual, both->cv.residual);
  const bool better = c.gain_t > options.choice.min_t &&
                      both->cv.rmse < (1.0 - options.choice.min_gain) * alone.rmse;
  const bool determines = !better && determines_weak(cal.fit, both->fit, fo, options, c);
  if (!better && !determines && options.data != AccelData::kBoth)
    return keep_poses(AccelDataReason::kMotionNotBetter);
  c.reason = better       ? AccelDataReason::kMotionPredictsBetter
             : determines ? AccelDataReason::kMotionDeterminesWeak
                          : AccelDataReason::kAsked;
  cal.data = AccelData::kBoth;
  cal.fit = std::move(both->fit);
  cal.cross_validation = std::move(both->cv);
  cal.quasi_static = std::move(both->kept);
  cal.quasi_static_summary = both->summary;
  cal.model_choice.reset();
  add_note(cal, DiagnosticCode::kDataChoice,
           fmt::format("accelerometer data: both ({}); the motion: {}", describe(c, units),
                       motion_note(cal.quasi_static_summary, units)),
           compared_figures(c));
  return cal;
}

}  // namespace

AccelCalibration calibrate_accel_with_motion(const io::ImuLog& log,
                                             const AccelCalibrationOptions& options) {
  if (options.data == AccelData::kTumble)
    return tumble_only(log, options, {AccelDataReason::kAsked, {}});
  // The white noise (three medians over the whole log) only needs the log: it is found on a
  // second thread while the poses are (whose own second thread is idle at first).
  std::future<Eigen::Vector3d> white_noise;
  if (!(options.data == AccelData::kAuto && extended_asked(options)))
    white_noise = std::async(std::launch::async, [&log] { return accel_white_noise(log); });
  std::optional<AccelCalibration> cal;
  try {
    cal = calibrate_accel_from_poses(log, options);
  } catch (const DataError& e) {
    // A refused extended model is not replaced by a linear tumble, nor is a log whose
    // refusal has a remedy (a timestamp gap, units to give): the tumble would share it.
    if (options.data == AccelData::kBoth || options.fit.model != models::AccelModelKind::kLinear ||
        e.remedy() != Remedy::kNone)
      throw;
    try {
      return tumble_only(log, options, {AccelDataReason::kNoUsablePoses, e.what()});
    } catch (const DataError& t) {
      throw DataError(fmt::format("{}; nor can a tumble stand in: {}", e.what(), t.what()),
                      e.remedy());
    }
  }
  return add_motion(log, options, std::move(*cal), std::move(white_noise));
}

}  // namespace plumb::calib::detail
