#include "plumb/detect/still_pose.hpp"

#include <cmath>
#include <limits>

#include "plumb/core/geometry.hpp"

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
  // One pass for the means, then one for the accelerometer's covariance about its mean (no
  // cancellation on raw counts), its six distinct terms only.
  Eigen::Vector3d am = Eigen::Vector3d::Zero(), gm = Eigen::Vector3d::Zero();
  double ts = 0;
  for (const auto& r : parts)
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (log.has_accel()) am += log.accel_raw[i];
      if (log.has_gyro()) gm += log.gyro_raw[i];
      if (log.has_temp()) ts += log.temp_c[i];
    }
  if (log.has_accel()) {
    am /= n;
    double c[6] = {};  // xx, xy, xz, yy, yz, zz
    for (const auto& r : parts)
      for (std::size_t i = r.begin; i < r.end; ++i) {
        const Eigen::Vector3d d = log.accel_raw[i] - am;
        c[0] += d[0] * d[0];
        c[1] += d[0] * d[1];
        c[2] += d[0] * d[2];
        c[3] += d[1] * d[1];
        c[4] += d[1] * d[2];
        c[5] += d[2] * d[2];
      }
    p.accel_mean_raw = am;
    p.accel_cov_raw << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
    p.accel_cov_raw /= std::max(1.0, n - 1);
  }
  if (log.has_gyro()) p.gyro_mean_raw = gm / n;
  p.temp_mean_c = log.has_temp() ? ts / n : std::numeric_limits<double>::quiet_NaN();
  return p;
}

}  // namespace

std::vector<StillPose> summarize_poses(const io::ImuLog& log,
                                       const std::vector<detect::SampleRange>& ranges,
                                       double merge_angle_deg) {
  std::vector<StillPose> out;
  if (ranges.empty()) return out;
  std::vector<std::vector<detect::SampleRange>> groups;
  std::optional<Ellipsoid> sphere;
  std::vector<Eigen::Vector3d> means;
  if (merge_angle_deg > 0 && log.has_accel() && ranges.size() >= 4) {
    for (const auto& r : ranges) means.push_back(mean_of(log.accel_raw, r));
    sphere = fit_sphere(means);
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
