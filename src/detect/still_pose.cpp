#include "plumb/detect/still_pose.hpp"

#include <cmath>
#include <limits>

#include "plumb/calib/ellipsoid_fit.hpp"

namespace plumb::detect {
namespace {

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& x, const detect::SampleRange& r) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t i = r.begin; i < r.end; ++i) m += x[i];
  return m / static_cast<double>(r.size());
}

StillPose summarize(const io::ImuLog& log, const std::vector<detect::SampleRange>& parts) {
  StillPose p;
  p.parts = parts;
  p.range = {parts.front().begin, parts.back().end};
  p.t_begin_s = log.t_s[p.range.begin];
  p.t_end_s = log.t_s[p.range.end - 1];
  std::size_t count = 0;
  for (const auto& r : parts) count += r.size();
  p.sample_count = count;
  const double n = static_cast<double>(count);
  if (log.has_accel()) {
    // Two passes: the mean, then the covariance about it (no cancellation on raw counts).
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& r : parts)
      for (std::size_t i = r.begin; i < r.end; ++i) m += log.accel_raw[i];
    m /= n;
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& r : parts)
      for (std::size_t i = r.begin; i < r.end; ++i) {
        const Eigen::Vector3d d = log.accel_raw[i] - m;
        c += d * d.transpose();
      }
    p.accel_mean_raw = m;
    p.accel_cov_raw = c / std::max(1.0, n - 1);
  }
  if (log.has_gyro()) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& r : parts)
      for (std::size_t i = r.begin; i < r.end; ++i) m += log.gyro_raw[i];
    p.gyro_mean_raw = m / n;
  }
  p.temp_mean_c = std::numeric_limits<double>::quiet_NaN();
  if (log.has_temp()) {
    double s = 0;
    for (const auto& r : parts)
      for (std::size_t i = r.begin; i < r.end; ++i) s += log.temp_c[i];
    p.temp_mean_c = s / n;
  }
  return p;
}

}  // namespace

std::vector<StillPose> summarize_poses(const io::ImuLog& log,
                                       const std::vector<detect::SampleRange>& ranges,
                                       double merge_angle_deg) {
  std::vector<StillPose> out;
  if (ranges.empty()) return out;
  std::vector<std::vector<detect::SampleRange>> groups;
  std::optional<calib::Ellipsoid> sphere;
  std::vector<Eigen::Vector3d> means;
  if (merge_angle_deg > 0 && log.has_accel() && ranges.size() >= 4) {
    for (const auto& r : ranges) means.push_back(mean_of(log.accel_raw, r));
    sphere = calib::fit_sphere(means);
  }
  const double cos_max = std::cos(merge_angle_deg * kPi / 180.0);
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    bool same = false;
    if (sphere && i > 0) {
      const Eigen::Vector3d a = (means[i - 1] - sphere->center).normalized();
      const Eigen::Vector3d b = (means[i] - sphere->center).normalized();
      same = a.dot(b) > cos_max;
    }
    if (same)
      groups.back().push_back(ranges[i]);
    else
      groups.push_back({ranges[i]});
  }
  out.reserve(groups.size());
  for (const auto& g : groups) out.push_back(summarize(log, g));
  return out;
}

AccelExtremes accel_extremes(const io::ImuLog& log) {
  AccelExtremes e;
  if (log.accel_raw.empty()) return e;
  e.lo = e.hi = log.accel_raw.front();
  for (const auto& a : log.accel_raw) {
    e.lo = e.lo.cwiseMin(a);
    e.hi = e.hi.cwiseMax(a);
  }
  return e;
}

unsigned saturated_axes(const io::ImuLog& log, const StillPose& pose, const AccelExtremes& ext) {
  if (pose.sample_count == 0 || pose.parts.empty()) return 0;
  std::array<std::size_t, 3> pinned{};
  std::array<bool, 3> varies{};
  const Eigen::Vector3d& first = log.accel_raw[pose.parts.front().begin];
  for (const auto& part : pose.parts)
    for (std::size_t i = part.begin; i < part.end; ++i)
      for (int k = 0; k < 3; ++k) {
        const double v = log.accel_raw[i][k];
        pinned[k] += v == ext.lo[k] || v == ext.hi[k];
        varies[k] = varies[k] || v != first[k];
      }
  unsigned axes = 0;
  for (int k = 0; k < 3; ++k)
    if (2 * pinned[k] >= pose.sample_count && (varies[(k + 1) % 3] || varies[(k + 2) % 3]))
      axes |= 1u << k;
  return axes;
}

}  // namespace plumb::detect
