#pragma once
/// @file
/// A finished log replayed for the page (`plumb view LOG`): the still intervals and poses the
/// batch detector finds in the whole log (detect::detect_poses, what `plumb inspect` and
/// `plumb calibrate` take), sliced at a fixed step of log time so a page can scrub through
/// the recording. At each moment: the poses whose hold has ended, their cells, motions and
/// running accelerometer fit (capture::PoseProgress, as the live session has them), whether
/// that moment lies in a still interval, and the magnetometer's readings so far with their
/// ellipsoid. docs/live_view.md says why a finished log is not fed through the live session.

#include <string>
#include <vector>

#include "plumb/capture/live_snapshot.hpp"
#include "plumb/detect/poses.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::view {

struct ReplayOptions {
  detect::PoseDetectionOptions detection;  ///< the batch detector's (inspect's defaults)
  /// What the protocol needs (poses, coverage, rotation) and the running fit; its still
  /// start and hold settings are the live session's and unused here.
  capture::LiveSessionOptions protocol;
};

/// The states of a replay, one every `step_s` of log time from the first sample, the last
/// one at the last sample.
struct Replay {
  double step_s = 0.0;                         ///< [s]
  double end_s = 0.0;                          ///< the log's span [s]
  std::vector<double> t_s;                     ///< time of each state, from 0 [s]
  std::vector<capture::RecorderState> states;  ///< the log's state at each
  detect::PoseDetection detection;             ///< the whole log's, which the states slice
  std::string detection_error;                 ///< why there is none (no still interval)
  /// The index of the state at or before `t_s` (clamped to the time line).
  [[nodiscard]] std::size_t index_at(double t_s) const;
};

/// Replays `log` keeping a state every `step_s` [s] (> 0); `source` names the log in each
/// state. A log without a still interval, or without an accelerometer (a magnetometer's
/// alone), replays with no poses and says why (Replay::detection_error, and in each state's
/// completion). Throws InputError when the log has no samples.
Replay replay(const io::ImuLog& log, const ReplayOptions& options, double step_s,
              const std::string& source);

/// The span of the time line a replay of `log` runs on: the IMU's samples, or the
/// magnetometer's in a log without an accelerometer [s].
double replay_span_s(const io::ImuLog& log);

/// A step that keeps at most `max_states` states of a log `span_s` long, and no finer than
/// `finest_s` [s].
double replay_step(double span_s, std::size_t max_states = 2000, double finest_s = 0.25);

}  // namespace plumb::view
