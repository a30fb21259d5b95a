#pragma once
/// @file
/// Choosing the accelerometer model by how well it predicts poses it has not seen
/// (`--acc-model auto`). Each pose is left out in turn, the model refitted on the
/// others (from the full fit, the weights kept), and the left-out pose's |a| − g predicted:
/// the leave-one-pose-out (LOPO) residual. A model with more terms always fits the training
/// poses better; only the held-out residual can show whether the terms are real.
///
/// The rule: an extended model replaces linear only when it predicts the held-out poses
/// better by a margin the pose-to-pose scatter cannot explain: the mean of the paired
/// differences d_j = e_linear,j² − e_model,j² must exceed `min_t` standard errors of that mean
/// (one-sided) and the LOPO RMSE must fall by at least `min_gain`. Among the models that
/// pass, the lowest LOPO RMSE wins.

#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/accel_fit.hpp"

namespace plumb::calib {

/// Leave-one-pose-out residuals of one fitted model.
struct AccelCrossValidation {
  std::vector<std::size_t> held_out;  ///< indices of the poses held out (pieces are not)
  std::vector<double> residual;       ///< |a| − g of each held-out pose, predicted [out units]
  double rmse = 0.0;                  ///< RMS of `residual` [out units]
};

/// Refits `full` (the fit of `poses` with `options`) once per whole pose, without it, and
/// predicts it. Poses that are pieces (StillPose::piece_of) stay in every training set.
AccelCrossValidation cross_validate_accel(const std::vector<detect::StillPose>& poses,
                                          const AccelFitOptions& options,
                                          const AccelFitSummary& full);

/// The paired t statistic of the held-out gain of `b` over `a`: the mean of e_a,j² − e_b,j²
/// over its standard error (positive when b predicts better; 0 with fewer than 3 pairs or
/// unequal lengths). The rule every model and data choice uses.
double paired_gain_t(const std::vector<double>& a, const std::vector<double>& b);

/// One candidate of the choice.
struct AccelModelTrial {
  models::AccelModelKind kind = models::AccelModelKind::kLinear;
  int parameters = 9;
  std::optional<AccelFitSummary> fit;  ///< unset when the model could not be fitted
  AccelCrossValidation cv;
  /// The paired t statistic of the gain over the linear model (0 for it).
  double t_vs_linear = 0.0;
  FitStatus status = FitStatus::kNotRun;  ///< kRefused: `failure` says why
  std::string failure;                    ///< why it was not fitted, if it was not
};

struct AccelModelChoiceOptions {
  std::vector<models::AccelModelKind> candidates = {
      models::AccelModelKind::kLinear, models::AccelModelKind::kQuadratic,
      models::AccelModelKind::kAsymmetric, models::AccelModelKind::kTemperature};
  double min_t = 2.0;      ///< standard errors the held-out gain must exceed
  double min_gain = 0.05;  ///< fraction the LOPO RMSE must fall by

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

struct AccelModelChoice {
  std::vector<AccelModelTrial> trials;  ///< the linear model first
  std::size_t chosen = 0;               ///< index into trials; 0: no extended model passed
  double min_t = 0.0, min_gain = 0.0;   ///< the rule it was chosen by (the options')
};

/// Why the choice chose as it did, in one sentence (the model-choice table's last line).
std::string describe(const AccelModelChoice& choice);

/// Fits every candidate to `poses` (`base.model` is ignored), cross-validates each and
/// chooses. linear must be fittable (its DataError propagates); an extended model that cannot
/// be fitted (no temperature, terms the poses cannot separate) is listed with its failure.
AccelModelChoice choose_accel_model(const std::vector<detect::StillPose>& poses,
                                    const AccelFitOptions& base,
                                    const AccelModelChoiceOptions& options = {});

}  // namespace plumb::calib
