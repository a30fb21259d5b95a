#pragma once
/// @file
/// plumb: calibrate an IMU's accelerometer, gyroscope and magnetometer without a turntable.
/// The umbrella header: every public header, and the four calls most programs need, in
/// namespace plumb:
///
///     #include <plumb/plumb.hpp>
///
///     plumb::ImuLog log = plumb::read_log("session.csv");               // ReadOptions optional
///     plumb::CalibrationResult r = plumb::calibrate(log);               // CalibrationOptions
///     optional plumb::write_calibration(r.calibration, "calib.yaml");            // atomic
///     plumb::ImuCalibration c = plumb::load_calibration("calib.yaml");  // or imu_tk .calib
///
/// The library is a folder per stage of the data flow: io (logs in, files out) → detect
/// (still intervals, poses) → calib (the fits and their pipeline) → models (the calibration
/// as values) → formats, report, eval; beside them noise (Allan deviation), plan (expected
/// uncertainty), capture (live recording), sim (simulated recordings) and history (every
/// calibration of a device kept in a store, their repeatability and drift). Frames and units
/// are written into names: a `*_raw` vector is a reading as logged (input units, possibly
/// counts), the same name without `_raw` is calibrated (output units); `_s`, `_hz`, `_deg`
/// suffixes give the unit where it is not the SI one or is easy to mix up.

// core
#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/linalg.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/core/units.hpp"
// models
#include "plumb/models/accel_model.hpp"
#include "plumb/models/gyro_model.hpp"
#include "plumb/models/imu_calibration.hpp"
#include "plumb/models/mag_model.hpp"
#include "plumb/models/noise_model.hpp"
// io
#include "plumb/io/atomic_file.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/corrected_log.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/log_rows.hpp"
#include "plumb/io/memory_log.hpp"
// detect
#include "plumb/detect/poses.hpp"
#include "plumb/detect/static_detector.hpp"
#include "plumb/detect/still_level.hpp"
#include "plumb/detect/still_pose.hpp"
// calib
#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/accel_fit.hpp"
#include "plumb/calib/accel_model_choice.hpp"
#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/calib/pipeline.hpp"
// formats
#include "plumb/formats/autopilot_params.hpp"
#include "plumb/formats/c_header.hpp"
#include "plumb/formats/equations.hpp"
#include "plumb/formats/imu_tk.hpp"
#include "plumb/formats/json.hpp"
#include "plumb/formats/json_writer.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/formats/load_calibration.hpp"
// history
#include "plumb/history/chi_square.hpp"
#include "plumb/history/parameters.hpp"
#include "plumb/history/repeatability.hpp"
#include "plumb/history/store.hpp"
// noise, plan, eval
#include "plumb/eval/compare.hpp"
#include "plumb/noise/allan.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/noise/noise_fit.hpp"
#include "plumb/plan/plan.hpp"
// capture, report, sim
#include "plumb/capture/line_parser.hpp"
#include "plumb/capture/live_session.hpp"
#include "plumb/capture/recorder.hpp"
#include "plumb/capture/serial_port.hpp"
#include "plumb/report/adev_plot.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "plumb/report/envelope.hpp"
#include "plumb/report/html_report.hpp"
#include "plumb/report/track_report.hpp"
#include "plumb/sim/mag_simulator.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/sim/random.hpp"
#include "plumb/sim/still_simulator.hpp"
// track
#include "plumb/track/filter_model.hpp"
#include "plumb/track/track_stream.hpp"
#include "plumb/track/tracker.hpp"

namespace plumb {

using io::ImuLog;
using io::read_log;
using io::read_split_logs;
using io::ReadOptions;
using io::SplitPaths;

using calib::calibrate;
using calib::CalibrationOptions;
using calib::CalibrationResult;

using io::write_calibration;
using models::ImuCalibration;

using formats::load_calibration;
using formats::LoadOptions;

}  // namespace plumb
