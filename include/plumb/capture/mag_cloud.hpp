#pragma once
/// @file
/// The magnetometer's readings of a live recording, thinned to a bounded cloud a page can
/// draw: every reading while there is room, then every second one, every fourth, ... (the
/// stride doubles each time the cloud fills, and the points kept are those on the stride), so
/// the cloud spans the whole recording evenly at any length.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace plumb::capture {

class MagCloud {
 public:
  /// At most `max_points` (>= 2) kept.
  explicit MagCloud(std::size_t max_points = 600);
  /// One reading [raw units]; a reading that is not finite is ignored.
  void add(const Eigen::Vector3d& mag_raw);
  [[nodiscard]] const std::vector<Eigen::Vector3d>& points() const { return points_; }
  /// Readings seen [1].
  [[nodiscard]] std::size_t seen() const { return seen_; }

 private:
  std::size_t max_, stride_ = 1, seen_ = 0;
  std::vector<Eigen::Vector3d> points_;
};

}  // namespace plumb::capture
