#pragma once
/// @file
/// What the live page shows at one moment, and its JSON (the `/state` endpoint and each
/// Server-Sent Event): the recording's state (capture::RecorderState), whether it is over,
/// and at the end the calibration written, figure by figure as in its file.

#include <optional>
#include <string>
#include <utility>

#include "plumb/capture/live_snapshot.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::view {

/// Where a replayed log is on its time line (plumb view LOG).
struct ReplayPosition {
  double t_s = 0.0;     ///< the moment shown, since the log's first sample [s]
  double end_s = 0.0;   ///< the log's span [s]
  double step_s = 0.0;  ///< the time between the snapshots kept [s]
};

/// The page's data at one moment.
struct ViewState {
  ViewState() = default;
  explicit ViewState(capture::RecorderState state, bool is_done = false, std::string why = {})
      : live(std::move(state)), done(is_done), end(std::move(why)) {}

  capture::RecorderState live;
  bool done = false;             ///< the recording is over (the end state, then the calibration)
  std::string end;               ///< why it ended (capture::to_string(RecordEnd)), when done
  std::string calibration_path;  ///< the file written, when one was
  std::optional<models::ImuCalibration> calibration;  ///< its blocks, as written
  std::string calibration_error;         ///< why no calibration was written, when done without one
  bool report = false;                   ///< `/report` serves the HTML report
  std::optional<ReplayPosition> replay;  ///< a replayed log's position (none while recording)
};

/// The JSON object of `state`: numbers at full precision (formats/json_writer.hpp), cells by
/// index (capture::coverage_directions() order) with their names and directions.
std::string to_json(const ViewState& state);

}  // namespace plumb::view
