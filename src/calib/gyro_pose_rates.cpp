#include "calib/gyro_pose_rates.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>

namespace plumb::calib::detail {

PoseRateFit fit_pose_rates(const std::vector<detect::StillPose>& poses,
                           const AccelToFrameAt& mps2) {
  PoseRateFit f;
  f.poses = poses.size();
  if (poses.size() < 5) return f;
  Eigen::MatrixXd X(static_cast<Eigen::Index>(poses.size()), 4);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(poses.size()), 3);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    X(r, 0) = 1.0;
    X.block<1, 3>(r, 1) = mps2(poses[i].accel_mean_raw, poses[i].temp_mean_c).transpose();
    Y.row(r) = poses[i].gyro_mean_raw.transpose();
  }
  const Eigen::Matrix4d XtX = X.transpose() * X;
  // Poses with gravity along one or two axes only leave H's other columns free.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(
      XtX.block<3, 3>(1, 1) - XtX.block<3, 1>(1, 0) * XtX.block<1, 3>(0, 1) / XtX(0, 0));
  f.determined = es.eigenvalues().minCoeff() > 1e-3 * es.eigenvalues().maxCoeff();
  const Eigen::RowVector3d mean = Y.colwise().mean();
  f.ss_constant = (Y.rowwise() - mean).squaredNorm();
  if (!f.determined) return f;
  const Eigen::Matrix4d inv = XtX.inverse();
  const Eigen::Matrix<double, 4, 3> C = inv * X.transpose() * Y;  // rows: b, then Hᵀ
  f.b = C.row(0).transpose();
  f.H = C.bottomRows<3>().transpose();
  const Eigen::MatrixXd R = Y - X * C;
  f.ss_linear = R.squaredNorm();
  const double dof = static_cast<double>(poses.size()) - 4.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double s2 = R.col(axis).squaredNorm() / std::max(1.0, dof);
    f.b_sigma[axis] = std::sqrt(s2 * inv(0, 0));
    for (int c = 0; c < 3; ++c) f.H_sigma(axis, c) = std::sqrt(s2 * inv(1 + c, 1 + c));
  }
  return f;
}

GyroCalibration::PoseRates pose_rate_evidence(const PoseRateFit& pr, double to_out) {
  const double n = static_cast<double>(pr.poses);
  GyroCalibration::PoseRates p;
  p.poses = pr.poses;
  p.spread_constant = std::sqrt(pr.ss_constant / std::max(1.0, 3 * n)) * to_out;
  if (pr.determined) {
    p.spread_linear = std::sqrt(pr.ss_linear / std::max(1.0, 3 * n)) * to_out;
    const double dof = 3 * n - 12;
    if (dof > 0 && pr.ss_linear > 0)
      p.f_statistic = ((pr.ss_constant - pr.ss_linear) / 9) / (pr.ss_linear / dof);
  }
  return p;
}

std::optional<BiasTemperatureLine> bias_temperature_line(
    const io::ImuLog& log, const detect::SampleRange& ss,
    const std::vector<detect::StillPose>& poses, const RateCorrection* correction) {
  if (!log.has_temp()) return std::nullopt;
  std::vector<std::pair<double, Eigen::Vector3d>> pts;
  auto add_range = [&](std::size_t a, std::size_t e) {
    if (e <= a) return;
    double tc = 0;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    for (std::size_t i = a; i < e; ++i) {
      tc += log.temp_c[i];
      w += log.gyro_raw[i];
      if (correction && !correction->H.isZero(0.0))
        w -= correction->H * correction->accel_mps2(log.accel_raw[i], log.temp_c[i]);
    }
    pts.emplace_back(tc / static_cast<double>(e - a), w / static_cast<double>(e - a));
  };
  const auto piece = static_cast<std::size_t>(std::max(1.0, 5.0 * log.rate_hz));
  for (std::size_t a = ss.begin; a + piece <= ss.end; a += piece) add_range(a, a + piece);
  for (std::size_t i = 1; i < poses.size(); ++i)
    for (const auto& r : poses[i].parts) add_range(r.begin, r.end);
  double lo = 1e300, hi = -1e300, mean_t = 0;
  for (const auto& p : pts) {
    lo = std::min(lo, p.first);
    hi = std::max(hi, p.first);
    mean_t += p.first;
  }
  if (pts.size() < 3 || hi - lo < 0.5) return std::nullopt;
  mean_t /= static_cast<double>(pts.size());
  BiasTemperatureLine line;
  line.ref_temp_c = std::round(mean_t * 10.0) / 10.0;
  line.span_c = hi - lo;
  line.points = pts.size();
  double sxx = 0, sx = 0;
  Eigen::Vector3d sxy = Eigen::Vector3d::Zero(), sy = Eigen::Vector3d::Zero();
  for (const auto& [tc, w] : pts) {
    sx += tc - line.ref_temp_c;
    sxx += (tc - line.ref_temp_c) * (tc - line.ref_temp_c);
    sxy += (tc - line.ref_temp_c) * w;
    sy += w;
  }
  const double n = static_cast<double>(pts.size());
  const double det = n * sxx - sx * sx;
  line.slope = (n * sxy - sx * sy) / det;
  line.bias_at_ref = (sxx * sy - sx * sxy) / det;
  // 1-sigma from the scatter about the line (the points scatter by bias instability more than
  // by white noise, so the residual, not the sample counts, sets it).
  Eigen::Vector3d ss_res = Eigen::Vector3d::Zero();
  for (const auto& [tc, w] : pts)
    ss_res += (w - line.bias_at_ref - line.slope * (tc - line.ref_temp_c)).cwiseAbs2();
  const Eigen::Vector3d s2 = ss_res / std::max(1.0, n - 2.0);
  line.slope_sigma = (s2 * n / det).cwiseSqrt();
  line.bias_sigma = (s2 * sxx / det).cwiseSqrt();
  return line;
}

}  // namespace plumb::calib::detail
