#pragma once
/// @file
/// A live recording at one moment as plain data: the stream's counts (the recorder's) and
/// the live session's state (still start, hold, poses and their directions, coverage, the
/// suggested cell, rotation, the accelerometer fit, completion). Every front end reads this
/// one struct: the terminal display of `plumb record`, the browser page (view/state_json.hpp
/// renders it as JSON) and the tests.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "plumb/capture/live_session.hpp"
#include "plumb/capture/mag_ellipsoid.hpp"
#include "plumb/capture/pose_progress.hpp"

namespace plumb::capture {

/// The accelerometer fit of the live session, as a front end shows it.
enum class LiveFitStatus {
  kNotRun,  ///< fewer poses than the fit needs
  kExact,   ///< fitted, but the poses are so few that they fit the 9 parameters exactly
  kFitted,  ///< fitted: `fit_rmse` holds the residual
  kFailed,  ///< the last attempt failed: `fit_message` says why
};
/// "not run", "exact", "fitted", "failed".
std::string_view to_string(LiveFitStatus s);

/// One pose held, as a front end draws it.
struct LivePose {
  double t_begin_s = 0.0, t_end_s = 0.0;                ///< time span [s]
  std::size_t samples = 0;                              ///< samples averaged [1]
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< gravity, body axis up (unit)
  int cell = -1;                                        ///< its coverage cell
  /// RMS over the axes of the accelerometer's standard deviation in the hold [raw units]:
  /// the hold's quality (a steadier hold, a better-determined mean).
  double accel_sd = 0.0;
};

/// One motion between consecutive poses, as a front end shows it (capture::PoseMotion).
struct LiveMotion {
  double t_begin_s = 0.0, t_end_s = 0.0;           ///< end of a hold, start of the next [s]
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  ///< unit, body frame; zero if no turn seen
  double angle_deg = 0.0;                          ///< [deg]
};

/// One accelerometer parameter's noise amplification in the live fit.
struct LiveAmplification {
  std::string name;    ///< "b_x" .. "t_zy"
  double value = 0.0;  ///< [1]
};

/// Everything a front end shows at one moment, as data.
struct RecorderState {
  // The stream and the file (the recorder's; a replayed log fills what it knows).
  std::string source;             ///< the port's path, or "stdin"
  std::string output;             ///< the file the stream is saved in
  double wall_s = 0.0;            ///< since the recorder started [s]
  std::uint64_t lines_saved = 0;  ///< lines in the saved file [1]
  std::uint64_t lines_read = 0;   ///< lines the parser read (a line over 4096 bytes is cut) [1]
  std::uint64_t bad_lines = 0;    ///< lines that did not fit the layout [1]
  std::string first_bad_message;  ///< "line 17: expected 7 fields, found 4", or empty
  std::uint64_t samples = 0;      ///< samples parsed [1]
  bool layout_known = false;      ///< the stream's columns are decided
  std::size_t dropped_tail_bytes = 0;  ///< bytes of a line still arriving at the stop, unsaved

  // The sensor now.
  LiveState state = LiveState::kWaiting;  ///< waiting, still start, still or moving
  double recorded_s = 0.0;                ///< time span of the samples [s]
  double still_start_remaining_s = 0.0;   ///< still start still to hold [s], 0 once done
  double still_start_s = 0.0;             ///< the still start wanted [s]
  bool still_start_done = false;          ///< the still start has been held
  int still_start_restarts = 0;           ///< times a movement restarted its countdown [1]
  double still_for_s = 0.0;               ///< length of the current still hold [s], 0 moving
  double min_hold_s = 0.0;                ///< a hold this long is a pose [s]
  int current_cell = -1;                  ///< coverage cell pointing up now, -1 before data
  Eigen::Vector3d current_direction = Eigen::Vector3d::Zero();  ///< gravity now (unit), or 0

  // The protocol so far.
  std::size_t poses = 0;                          ///< poses captured, the still start included [1]
  std::size_t min_poses = 0;                      ///< poses the protocol needs [1]
  std::vector<LivePose> pose_list;                ///< each pose, the still start first
  std::array<int, kCoverageCells> cell_counts{};  ///< poses in each coverage cell [1]
  int cells_covered = 0;                          ///< cells holding a pose [1]
  int cells_needed = 0;                           ///< cells the protocol needs [1]
  int suggested_cell = -1;  ///< the cell to fill next, -1 when every cell is covered
  bool has_gyro = false;    ///< the stream has gyroscope columns
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  ///< about body x, y, z [deg]
  std::vector<LiveMotion> motions;  ///< one between each pair of consecutive poses
  double min_rotation_deg = 0.0;    ///< rotation the protocol needs about each axis [deg]

  // The live accelerometer fit.
  LiveFitStatus fit = LiveFitStatus::kNotRun;  ///< see LiveFitStatus
  double fit_rmse = 0.0;                       ///< RMS of |a| − g [g] when kFitted
  std::size_t fit_poses = 0;                   ///< poses of the last fit [1]
  std::size_t fit_min_poses = 0;               ///< the fit runs from this many poses [1]
  std::string fit_message;                     ///< why the last attempt failed, when kFailed
  /// Of the last successful fit (kExact, kFitted): each parameter's noise amplification, the
  /// worst of them, and the parameters weakly determined (amplification above the warn level).
  std::vector<LiveAmplification> amplification;
  double worst_amplification = 0.0;
  std::vector<std::string> weak_parameters;

  Completion completion;  ///< complete, or what the protocol still misses

  // The magnetometer (the recorder's; empty without magnetometer columns).
  std::vector<Eigen::Vector3d> mag_points;  ///< readings thinned evenly (MagCloud) [raw]
  std::size_t mag_samples = 0;              ///< readings received [1]
  /// The ellipsoid fitted to `mag_points`, once they pin one (MagEllipsoidTracker).
  std::optional<MagEllipsoid> mag_ellipsoid;
  std::string mag_fit_message;  ///< why there is none yet, once a fit was tried
};

/// The session's part of the state (every field from `state` on); the stream's fields are
/// left as default-constructed for the caller to fill.
RecorderState snapshot(const LiveSession& session);

/// The poses' part of the state (poses, directions, cells, motions, rotation, the fit) from
/// `progress`; `snapshot` and a finished log's replay share it. Completion is left to the
/// caller (the live session adds its still start).
void add_progress(RecorderState& state, const PoseProgress& progress, bool has_gyro);

}  // namespace plumb::capture
