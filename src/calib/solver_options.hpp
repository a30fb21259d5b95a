#pragma once
// Internal to the calibrators: the Ceres settings every fit of ours shares. Levenberg–Marquardt,
// silent, with the fit's own iteration limit, tolerances and linear solver; the fits are small
// (9-15 parameters), so a dense solver and, unless said, one thread.

#include <ceres/ceres.h>

namespace plumb::calib::detail {

/// Ceres's three convergence tolerances (function, gradient, parameter).
struct Tolerances {
  double function = 1e-16;
  double gradient = 1e-16;
  double parameter = 1e-16;
};

inline ceres::Solver::Options lm_options(int max_iterations, Tolerances tol,
                                         ceres::LinearSolverType linear = ceres::DENSE_QR,
                                         int threads = 1) {
  ceres::Solver::Options so;
  so.linear_solver_type = linear;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = tol.function;
  so.gradient_tolerance = tol.gradient;
  so.parameter_tolerance = tol.parameter;
  so.logging_type = ceres::SILENT;
  so.num_threads = threads;
  return so;
}

}  // namespace plumb::calib::detail
