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
/// Directions: a pose's gravity direction is the body axis pointing up, the direction of its
/// mean accelerometer reading; raw counts with an offset are taken about the centre of a
/// sphere through the pose means, and once the accelerometer fit runs, through its model.
/// Coverage counts the cells of 26 directions (the faces, edges and corners of a cube seen
/// from its centre) holding a pose. Rotation about each body axis sums, over consecutive
/// poses, the components of the rotation that carries one gravity direction onto the next,
/// which is the rotation the gyroscope fit can see (none about gravity).
///
/// The session needs no units: raw counts, g or m/s^2 alike.

#include <Eigen/Core>
#include <array>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/detect/still_pose.hpp"

namespace plumb::capture {

struct LiveSessionOptions {
  double still_start_s = 10.0;      ///< still start to count down [s]
  double window_s = 0.5;            ///< sliding variance window [s]
  double still_factor = 10.0;       ///< still: variance below this × the still start's [1]
  double min_hold_s = 2.0;          ///< a still stretch becomes a pose after this long [s]
  double merge_angle_deg = 2.0;     ///< a pose this close to the one before extends it [deg]
  std::size_t min_poses = 20;       ///< complete: at least this many poses, still start included
  double min_coverage = 0.5;        ///< complete: fraction of the 26 direction cells covered [1]
  double min_rotation_deg = 180.0;  ///< complete: rotation about every body axis [deg]
  std::size_t fit_every = 3;        ///< rerun the accelerometer fit every this many new poses
  /// The fit run on the poses (min_poses, units; gravity 1 g by default so the residual is
  /// in g whatever the raw units).
  calib::AccelFitOptions fit;

  bool IsValid(std::string* error) const;
};

/// What the sensor is doing now.
enum class LiveState {
  kWaiting,     ///< no sample yet
  kStillStart,  ///< counting down the still start
  kStill,       ///< held still (a pose once it lasts min_hold_s)
  kMoving,      ///< being turned
};
std::string_view to_string(LiveState s);

/// Direction cells of the coverage map: 26 unit vectors, in rings from +z down: +z; the
/// eight at 45 deg above the xy plane, by azimuth from +x counter-clockwise; the eight in
/// the xy plane; the eight 45 deg below; -z.
inline constexpr int kCoverageCells = 26;
const std::array<Eigen::Vector3d, kCoverageCells>& coverage_directions();
/// Name of a cell by the body axes that point up: "+Z", "+X+Y", "-X+Y-Z", ...
std::string coverage_cell_name(int cell);
/// The cell nearest to a unit direction.
int coverage_cell_of(const Eigen::Vector3d& direction);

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
  [[nodiscard]] const std::vector<detect::StillPose>& poses() const { return poses_; }
  /// Gravity direction (unit, body axis up) of each pose, under the current mapping.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& pose_directions() const { return dirs_; }
  /// Gravity direction of the latest sample (unit), or zero before any.
  [[nodiscard]] Eigen::Vector3d current_direction() const;
  /// Poses in each coverage cell.
  [[nodiscard]] const std::array<int, kCoverageCells>& cell_counts() const { return cells_; }
  [[nodiscard]] int cells_covered() const;
  [[nodiscard]] double coverage() const { return cells_covered() / double(kCoverageCells); }
  /// The cell to fill next: uncovered, farthest from every pose, an axis first while one of
  /// the six axis cells is empty; -1 when every cell is covered.
  [[nodiscard]] int suggested_cell() const;
  /// Rotation about the body x, y, z axes [deg] (see the file comment).
  [[nodiscard]] const Eigen::Vector3d& rotation_deg() const { return rotation_deg_; }
  [[nodiscard]] bool has_gyro() const { return has_gyro_; }

  /// The last accelerometer fit, if one succeeded, and the message of the last attempt
  /// (the DataError's text when it failed; empty before the first).
  [[nodiscard]] const std::optional<calib::AccelFitSummary>& fit() const { return fit_; }
  /// True when the latest fit attempt succeeded.
  [[nodiscard]] bool fit_ok() const { return fit_ok_; }
  [[nodiscard]] const std::string& fit_message() const { return fit_message_; }
  [[nodiscard]] std::size_t fit_poses() const { return fit_poses_; }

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
  void refresh();  // directions, cells, rotation, under the current mapping
  void maybe_fit();
  [[nodiscard]] Eigen::Vector3d direction_of(const Eigen::Vector3d& accel_raw) const;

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

  std::vector<Accum> accums_;
  std::vector<detect::StillPose> poses_;
  std::vector<Eigen::Vector3d> dirs_;
  std::array<int, kCoverageCells> cells_{};
  Eigen::Vector3d rotation_deg_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> center_;  // sphere centre of the pose means [raw]
  std::optional<calib::AccelFitSummary> fit_;
  bool fit_ok_ = false;  // the last attempt succeeded
  std::string fit_message_;
  std::size_t fit_poses_ = 0;
};

}  // namespace plumb::capture
