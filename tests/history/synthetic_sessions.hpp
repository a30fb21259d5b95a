#pragma once
// Sessions drawn from a known truth and covariance, without calibrating: many devices in
// milliseconds, for the repeatability and drift statistics' rates. Each session's values are
// truth + L·z (L·Lᵀ the session's true covariance, z standard normal); what it reports is
// that covariance times `reported_scale`².

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <random>

#include "plumb/history/store.hpp"

namespace plumb::test {

/// A covariance with correlations between every pair of components, from a fixed draw.
inline Eigen::MatrixXd correlated_covariance(int n, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> nd;
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = nd(rng);
  // Well conditioned: the identity plus a random part, scaled to about `sigma` per component.
  const Eigen::MatrixXd c = Eigen::MatrixXd::Identity(n, n) + 0.3 * a * a.transpose() / n;
  return sigma * sigma * c;
}

inline history::ParameterGroup drawn_group(const std::string& name, const Eigen::VectorXd& truth,
                                           const Eigen::MatrixXd& covariance, double reported_scale,
                                           std::mt19937_64& rng) {
  std::normal_distribution<double> nd;
  Eigen::VectorXd z(truth.size());
  for (Eigen::Index k = 0; k < z.size(); ++k) z[k] = nd(rng);
  const Eigen::MatrixXd L = covariance.llt().matrixL();
  history::ParameterGroup g;
  g.name = name;
  g.unit = "u";
  for (Eigen::Index k = 0; k < truth.size(); ++k) g.names.push_back("p" + std::to_string(k));
  g.value = truth + L * z;
  g.covariance = covariance * reported_scale * reported_scale;
  return g;
}

}  // namespace plumb::test
