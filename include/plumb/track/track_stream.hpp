#pragma once
/// @file
/// The tracking filter over a stream in constant memory: a log read row by row (io::RowSource,
/// any length), or a live text stream (a serial port, standard input) read as `plumb record`
/// reads it. Each calls `on_state` with every `every`-th estimate as it goes.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "plumb/capture/line_parser.hpp"
#include "plumb/capture/serial_port.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/track/tracker.hpp"

namespace plumb::track {

/// Called with an estimate (every `every`-th sample; never when `every` is 0).
using StateSink = std::function<void(const TrackState&)>;
/// Called with bytes read so far and in all (for progress).
using Progress = std::function<void(std::uint64_t done, std::uint64_t total)>;

/// Streams `rows` (every column of a log; the time column, or ReadOptions::rate_hz /
/// the preamble's rate without one) through a Tracker. Throws InputError naming the file and
/// line on a row the filter cannot take.
TrackResult track_rows(io::RowSource& rows, const io::ReadOptions& read,
                       const models::ImuCalibration& calibration, const TrackOptions& options,
                       std::size_t every, const StateSink& on_state, const Progress& progress = {});

/// Reads `source` until it closes or `*stop` turns true (checked ten times a second), parsing
/// lines as `plumb record` does, and tracks every sample with accelerometer and gyroscope
/// readings.
TrackResult track_live(capture::FdReader& source, const capture::LineParserOptions& parser,
                       const models::ImuCalibration& calibration, const TrackOptions& options,
                       std::size_t every, const StateSink& on_state,
                       const std::atomic<bool>* stop = nullptr);

/// The CSV header of the per-sample output: time [s], the quaternion R_w_b (qw, qx, qy, qz),
/// the gyroscope bias and its 1-sigma [rad/s], the accelerometer bias and its 1-sigma [m/s²],
/// `still` (0/1: the block passed the still gate), `observed` (bits kObservedGyro x, y, z =
/// 1, 2, 4 and kObservedAccel x, y, z = 8, 16, 32 of components observed now) and with a
/// magnetometer its offset, the field norm [field units] and the dip [deg].
std::string csv_header(bool with_mag);
/// One row of that CSV, appended to `out`.
void append_csv_row(std::string& out, const TrackState& state, bool with_mag);

}  // namespace plumb::track
