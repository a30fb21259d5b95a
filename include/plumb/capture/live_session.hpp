#pragma once
/// @file
/// The state of a calibration recording as it is being made, sample by sample, so a user
/// holding the sensor can be told what to do next: keep still for the still start, hold this
/// pose, turn it so that an uncovered direction points up, stop.
///
/// Still or moving: the per-axis variance of the accelerometer (and gyroscope) over the last
/// `window_s`, against `still_factor` × its value over the still start; the still start itself
/// is the first `still_start_s` during which that variance stays within `still_factor` of the
/// quietest window seen (a twitch restarts the countdown); the still level and the test against
/// it are the batch detector's (detect/still_level.hpp). A still stretch becomes a pose once
/// it has lasted `min_hold_s`; one held in the same direction as the pose before it (within
/// `merge_angle_deg`, a twitch) extends that pose.
///
/// Directions, coverage, the motions between poses and the running fit are PoseProgress's
/// (pose_progress.hpp), fed each hold as it becomes a pose.
///
/// The session needs no units: raw counts, g or m/s^2 alike.

#include <Eigen/Core>
#include <array>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/capture/coverage_cells.hpp"
#include "plumb/capture/live_session_options.hpp"
#include "plumb/capture/pose_progress.hpp"
#include "plumb/detect/still_pose.hpp"

namespace plumb::capture {

/// What the sensor is doing now.
enum class LiveState {
  kWaiting,     ///< no sample yet
  kStillStart,  ///< counting down the still start
  kStill,       ///< held still (a pose once it lasts min_hold_s)
  kMoving,      ///< being turned
};
std::string_view to_string(LiveState s);

/// Whether the protocol is complete, and what it still lacks.
struct Completion {
  bool complete = false;
  std::vector<std::string> missing;  ///< one phrase each, e.g. "8 more poses (12 of 20)"
};

class LiveSession {
 public:
  explicit LiveSession(LiveSessionOptions options = {});

  /// One sample: time [s], accelerometer [raw units], gyroscope [raw units] or null. Samples
  /// must come in time order; one whose time does not increase is ignored.
  void add(double t_s, const Eigen::Vector3d& accel_raw, const Eigen::Vector3d* gyro_raw);

  [[nodiscard]] LiveState state() const { return state_; }
  /// Seconds of the still start still to hold (0 once it is done).
  [[nodiscard]] double still_start_remaining_s() const;
  [[nodiscard]] bool still_start_done() const { return still_start_done_; }
  /// How many times a movement restarted the still start countdown.
  [[nodiscard]] int still_start_restarts() const { return restarts_; }
  /// How long the sensor has been still [s] (0 while moving).
  [[nodiscard]] double still_for_s() const;
  /// Samples seen, and the time span [s].
  [[nodiscard]] std::size_t samples() const { return samples_; }
  [[nodiscard]] double elapsed_s() const { return samples_ ? t_last_ - t_first_ : 0.0; }

  /// Poses captured so far (the still start first), as the calibrators take them.
  [[nodiscard]] const std::vector<detect::StillPose>& poses() const { return progress_.poses(); }
  /// Gravity direction (unit, body axis up) of each pose, under the current mapping.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& pose_directions() const {
    return progress_.directions();
  }
  /// Gravity direction of the latest sample (unit), or zero before any.
  [[nodiscard]] Eigen::Vector3d current_direction() const;
  /// Poses in each coverage cell.
  [[nodiscard]] const std::array<int, kCoverageCells>& cell_counts() const {
    return progress_.cell_counts();
  }
  [[nodiscard]] int cells_covered() const { return progress_.cells_covered(); }
  [[nodiscard]] double coverage() const { return cells_covered() / double(kCoverageCells); }
  /// The cell to fill next: uncovered, farthest from every pose, an axis first while one of
  /// the six axis cells is empty; -1 when every cell is covered.
  [[nodiscard]] int suggested_cell() const { return progress_.suggested_cell(); }
  /// Rotation about the body x, y, z axes [deg] (see the file comment).
  [[nodiscard]] const Eigen::Vector3d& rotation_deg() const { return progress_.rotation_deg(); }
  [[nodiscard]] bool has_gyro() const { return has_gyro_; }

  /// The last accelerometer fit, if one succeeded, and the message of the last attempt
  /// (the DataError's text when it failed; empty before the first).
  [[nodiscard]] const std::optional<calib::AccelFitSummary>& fit() const { return progress_.fit(); }
  /// True when the latest fit attempt succeeded.
  [[nodiscard]] bool fit_ok() const { return progress_.fit_ok(); }
  [[nodiscard]] const std::string& fit_message() const { return progress_.fit_message(); }
  [[nodiscard]] std::size_t fit_poses() const { return progress_.fit_poses(); }
  /// The poses' progress: directions, cells, motions, the fit.
  [[nodiscard]] const PoseProgress& progress() const { return progress_; }

  /// Completion against the options' thresholds.
  [[nodiscard]] Completion completion() const;
  [[nodiscard]] bool complete() const { return completion().complete; }
  [[nodiscard]] const LiveSessionOptions& options() const { return options_; }

 private:
  struct Sample {
    double t;
    Eigen::Vector3d a, g;
  };
  struct Accum {  // running mean and scatter (Welford), accelerometer and gyroscope
    std::size_t n = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), gmean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
    double t0 = 0, t1 = 0;
    std::size_t i0 = 0, i1 = 0;
    void add(const Sample& s, std::size_t index);
    void merge(const Accum& o);
  };
  void window_variance(double& acc, double& gyr) const;
  void start_still_start(const Sample& s, std::size_t index, double va, double vg);
  void add_to_still_start(const Sample& s, std::size_t index, bool window_full, double floor);
  void add_after_still_start(const Sample& s, std::size_t index, double floor);
  void commit_hold();
  detect::StillPose pose_of(const Accum& a) const;

  LiveSessionOptions options_;
  LiveState state_ = LiveState::kWaiting;
  std::deque<Sample> window_;  // the last window_s, oldest first
  std::size_t samples_ = 0;
  double t_first_ = 0, t_last_ = 0;
  bool has_gyro_ = false;
  Eigen::Vector3d last_accel_ = Eigen::Vector3d::Zero();

  // Still start.
  bool still_start_done_ = false;
  double ss_begin_t_ = 0;
  double quietest_acc_ = 0, quietest_gyr_ = 0, ss_max_acc_ = 0, ss_max_gyr_ = 0;
  std::vector<double> ss_acc_var_, ss_gyr_var_;
  int restarts_ = 0;
  double noise_acc_ = 0, noise_gyr_ = 0;  // windowed variance norms of the still start

  // The current still stretch, and whether it is a pose yet.
  Accum hold_;
  bool holding_ = false;
  bool hold_is_pose_ = false;
  bool hold_merged_ = false;  // counted as an extension of the pose before
  Accum merged_base_;         // that pose as it was before the extension

  std::vector<Accum> accums_;  // each pose's running statistics
  PoseProgress progress_;
};

}  // namespace plumb::capture
