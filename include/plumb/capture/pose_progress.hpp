#pragma once
/// @file
/// A protocol's progress from its poses alone: each pose's gravity direction, the coverage
/// cells they fill and the cell to fill next, the motions between consecutive poses and the
/// rotation they add up to about each body axis, the running accelerometer fit, and what the
/// protocol still lacks. The live session (live_session.hpp) feeds it each hold as it becomes
/// a pose; a finished log's replay (view/replay.hpp) feeds it the poses the batch detector
/// found in the whole log.
///
/// Directions: a pose's gravity direction is the body axis pointing up, the direction of its
/// mean accelerometer reading; raw counts with an offset are taken about the centre of a
/// sphere through the pose means, and once the accelerometer fit runs, through its model.
/// A motion's axis and angle are those of the smallest rotation carrying one pose's gravity
/// direction onto the next: the part of the turn the gyroscope fit can see (none about
/// gravity). The rotation about each body axis sums, over the motions, the angle times the
/// axis's component along it.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/accel_fit.hpp"
#include "plumb/capture/coverage_cells.hpp"
#include "plumb/capture/live_session_options.hpp"
#include "plumb/detect/still_pose.hpp"

namespace plumb::capture {

/// The turn between two consecutive poses, as their gravity directions show it.
struct PoseMotion {
  std::size_t from = 0;                            ///< the pose before (the next is from + 1)
  double t_begin_s = 0.0, t_end_s = 0.0;           ///< end of that hold, start of the next [s]
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  ///< unit, body frame; zero if no turn seen
  double angle_deg = 0.0;                          ///< [deg]
};

class PoseProgress {
 public:
  /// Uses `options`' fit, fit_every, min_poses, min_coverage and min_rotation_deg.
  explicit PoseProgress(LiveSessionOptions options = {});

  /// A new pose, after the others in time: refits when due and refreshes the directions.
  void add(const detect::StillPose& pose);
  /// The last pose grown by a hold merged into it: refits when due and refreshes.
  void merge_into_last(const detect::StillPose& pose);
  /// The last pose's statistics as its hold goes on (no refresh: the mean barely moves).
  void update_last(const detect::StillPose& pose);

  [[nodiscard]] const std::vector<detect::StillPose>& poses() const { return poses_; }
  /// Gravity direction (unit, body axis up) of each pose, under the current mapping.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& directions() const { return dirs_; }
  /// The direction of a raw accelerometer reading under the current mapping (unit, or 0).
  [[nodiscard]] Eigen::Vector3d direction_of(const Eigen::Vector3d& accel_raw) const;
  [[nodiscard]] const std::array<int, kCoverageCells>& cell_counts() const { return cells_; }
  [[nodiscard]] int cells_covered() const;
  /// The cell to fill next: uncovered, farthest from every pose, an axis first while one of
  /// the six axis cells is empty; -1 when every cell is covered.
  [[nodiscard]] int suggested_cell() const;
  /// One motion between each pair of consecutive poses.
  [[nodiscard]] const std::vector<PoseMotion>& motions() const { return motions_; }
  /// Rotation about the body x, y, z axes [deg] (see the file comment).
  [[nodiscard]] const Eigen::Vector3d& rotation_deg() const { return rotation_deg_; }

  /// The last accelerometer fit, if one succeeded, and the message of the last attempt.
  [[nodiscard]] const std::optional<calib::AccelFitSummary>& fit() const { return fit_; }
  [[nodiscard]] bool fit_ok() const { return fit_ok_; }
  [[nodiscard]] const std::string& fit_message() const { return fit_message_; }
  [[nodiscard]] std::size_t fit_poses() const { return fit_poses_; }

  /// What the poses still lack against the options (poses, coverage, rotation when
  /// `has_gyro`, a fit), one phrase each, e.g. "8 more poses (12 of 20)".
  [[nodiscard]] std::vector<std::string> missing(bool has_gyro) const;
  [[nodiscard]] const LiveSessionOptions& options() const { return options_; }

 private:
  void maybe_fit();
  void refresh();  // directions, cells, motions, rotation, under the current mapping

  LiveSessionOptions options_;
  std::vector<detect::StillPose> poses_;
  std::vector<Eigen::Vector3d> dirs_;
  std::array<int, kCoverageCells> cells_{};
  std::vector<PoseMotion> motions_;
  Eigen::Vector3d rotation_deg_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> center_;  // sphere centre of the pose means [raw]
  std::optional<calib::AccelFitSummary> fit_;
  bool fit_ok_ = false;  // the last attempt succeeded
  std::string fit_message_;
  std::size_t fit_poses_ = 0;
};

}  // namespace plumb::capture
