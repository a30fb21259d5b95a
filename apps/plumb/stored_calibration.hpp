#pragma once
// --store/--device/--session: a calibration taken from a calibration store instead of a file
// (apply, export), and the note saying which session it is.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "plumb/io/log_reader.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::cli {

struct StoreChoice {
  std::string path, device;
  std::int64_t session = 0;  // 0: by the log's time (apply) or the latest (export)

  /// Adds --store, --device and --session to `app`; `by_default` says which session is taken
  /// without --session.
  void add_to(CLI::App& app, const std::string& by_default);
  /// The calibration for the log at `log` (by its time, or --session), noting which.
  [[nodiscard]] models::ImuCalibration calibration_for_log(const std::string& log,
                                                           const io::ReadOptions& read,
                                                           bool quiet) const;
  /// The latest calibration of the device (or --session), noting which.
  [[nodiscard]] models::ImuCalibration latest(bool quiet) const;
};

}  // namespace plumb::cli
