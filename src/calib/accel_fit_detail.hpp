#pragma once
// Internal to the accelerometer calibrator: the extended models' fit on pose means, shared
// by fit_accel (accel_calibrator.cpp) and the model choice (accel_model_choice.cpp).

#include <Eigen/Core>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"

namespace plumb::calib::detail {

/// One pose's term of the norm fit.
struct NormTerm {
  Eigen::Vector3d mean;  ///< pose mean [input units]
  double dtemp = 0.0;    ///< pose temperature − the model's reference [K] (0 if none)
  double sigma = 1.0;    ///< noise of the pose's |a| [out units]
  bool included = true;  ///< false: held out of this solve
};

/// The norm terms of `poses` for `model` with the weights `pose_sigma`.
std::vector<NormTerm> norm_terms(const std::vector<detect::StillPose>& poses,
                                 const models::AccelModel& model,
                                 const std::vector<double>& pose_sigma);

struct NormSolve {
  models::AccelModel model;
  bool converged = false;
  int iterations = 0;
  std::string message;
  double cost = 0.0;  ///< ½ Σ (r/σ)² over the included terms
  /// Weighted Jacobian d(r/σ)/dp of the included terms, [nine, extra] columns.
  Eigen::MatrixXd jacobian;
};

/// Minimises Σ ((|model(mean)| − g)/σ)² over the included terms, from `start` (its kind,
/// units and reference temperature are kept). With `want_jacobian` fills NormSolve::jacobian.
/// `refit`: a start already near the solution (a pose left out of a converged fit), where
/// a relative cost change of 1e-12 is converged.
NormSolve solve_norm(const std::vector<NormTerm>& terms, const models::AccelModel& start,
                     double gravity, int max_iterations, bool want_jacobian, bool refit = false);

/// Refits `s` (a linear fit of `poses`) with the extra terms of options.model: model,
/// residuals, covariance, sigma and extra_sigma, warnings. Throws DataError when the poses
/// cannot support the extended model (too few, the temperature not spanning
/// options.min_temp_span_k, or an extra term the poses cannot separate).
void refine_extended(const std::vector<detect::StillPose>& poses, const AccelFitOptions& options,
                     AccelFitSummary& s);

}  // namespace plumb::calib::detail
