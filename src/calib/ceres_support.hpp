#pragma once
// Internal to the calibrators: what every fit of ours shares with Ceres. The solver settings
// (Levenberg–Marquardt, silent, the fit's own iteration limit, tolerances and linear solver;
// the fits are small, 9-15 parameters, so a dense solver and, unless said, one thread), and the
// dense Jacobian at the solution the covariances are computed from.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <vector>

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

/// The residuals and the dense Jacobian (rows: residuals; columns: the parameters of
/// `options.parameter_blocks`, or every block in the order they were added) of `problem` at its
/// current parameters. `cost` and `residuals` may be null.
inline Eigen::MatrixXd dense_jacobian(ceres::Problem& problem,
                                      const ceres::Problem::EvaluateOptions& options,
                                      double* cost = nullptr,
                                      std::vector<double>* residuals = nullptr) {
  ceres::CRSMatrix crs;
  problem.Evaluate(options, cost, residuals, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)];
         k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  return J;
}

}  // namespace plumb::calib::detail
