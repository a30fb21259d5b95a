#include "plumb/capture/mag_cloud.hpp"

#include <algorithm>

namespace plumb::capture {

MagCloud::MagCloud(std::size_t max_points) : max_(std::max<std::size_t>(2, max_points)) {
  points_.reserve(max_);
}

void MagCloud::add(const Eigen::Vector3d& m) {
  if (!m.allFinite()) return;
  const std::size_t index = seen_++;
  if (index % stride_ != 0) return;
  if (points_.size() == max_) {
    // Full: keep the points on twice the stride (the even ones), then take this one if it is
    // on the new stride too.
    std::size_t kept = 0;
    for (std::size_t i = 0; i < points_.size(); i += 2) points_[kept++] = points_[i];
    points_.resize(kept);
    stride_ *= 2;
    if (index % stride_ != 0) return;
  }
  points_.push_back(m);
}

}  // namespace plumb::capture
