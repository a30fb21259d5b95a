#pragma once
/// @file
/// A finished log replayed through the live session, sample by sample as `plumb record`
/// would have seen it, its state kept at a fixed step of log time so a page can scrub
/// through the recording (`plumb view LOG`).

#include <string>
#include <vector>

#include "plumb/capture/live_snapshot.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::view {

/// The states of a replay, one every `step_s` of log time from the first sample, the last
/// one at the last sample.
struct Replay {
  double step_s = 0.0;                         ///< [s]
  double end_s = 0.0;                          ///< the log's span [s]
  std::vector<double> t_s;                     ///< time of each state, from 0 [s]
  std::vector<capture::RecorderState> states;  ///< the session's state at each
  /// The index of the state at or before `t_s` (clamped to the time line).
  [[nodiscard]] std::size_t index_at(double t_s) const;
};

/// Replays `log`'s accelerometer (and gyroscope) through a LiveSession with `options`,
/// keeping a state every `step_s` [s] (> 0). `source` names the log in each state.
Replay replay(const io::ImuLog& log, const capture::LiveSessionOptions& options, double step_s,
              const std::string& source);

/// A step that keeps at most `max_states` states of a log `span_s` long, and no finer than
/// `finest_s` [s].
double replay_step(double span_s, std::size_t max_states = 2000, double finest_s = 0.25);

}  // namespace plumb::view
