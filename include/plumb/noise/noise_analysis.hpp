#pragma once
/// @file
/// Noise characterisation of a still recording, end to end and streamed: the log is read row
/// by row (io::LogReader), each accelerometer and gyroscope axis is converted to SI units
/// (m/s², rad/s) and fed to one noise::AllanAccumulator, so memory is 8 bytes per axis per
/// sample whatever the log's size; then the overlapping Allan deviation of every axis and the
/// fit of its noise terms (noise::fit_noise).
///
/// Units: raw counts are turned into physical units by a calibration file (the models' full
/// matrices, applied per sample), or by a nominal scale (counts per g, counts per deg/s);
/// physical units come from the options, the column names, or (accelerometer) the still |a|.
///
/// Timestamps: the Allan deviation assumes even sampling at the mean rate. A step longer than
/// the gap threshold is a candidate; it is a gap when the clock stays behind the mean rate
/// afterwards (samples were lost), not when a burst of buffered samples catches it up (host
/// arrival times over USB or serial). A gap is refused (InputError naming the line), or with
/// split_gaps the log is cut there and the pieces pooled (no cluster spans a gap).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/models/noise_model.hpp"
#include "plumb/noise/allan.hpp"
#include "plumb/noise/noise_fit.hpp"

namespace plumb::noise {

struct NoiseAnalysisOptions {
  /// How to read the log; read.rate_hz overrides the timestamps' rate, read.accel_units and
  /// read.gyro_units the columns' units (unset: from the names, else detected).
  io::ReadOptions read;
  double accel_counts_per_g = 0;   ///< nominal scale of raw accel counts [counts/g]; 0: none
  double gyro_counts_per_dps = 0;  ///< nominal scale of raw gyro counts [counts/(deg/s)]; 0: none
  std::optional<models::ImuCalibration> calibration;  ///< models that map raw readings to physical
  bool split_gaps = false;  ///< cut the log at gaps instead of refusing it
  /// A step longer than this is a gap [s]; 0: max(25 mean sample periods, 0.25 s).
  double max_gap_s = 0;
  noise::AllanOptions allan;
  NoiseFitOptions fit;
  /// Called about every 65536 rows with (bytes read, file size), and once at the end.
  std::function<void(std::uint64_t, std::uint64_t)> progress;
  /// Called for every sample fed to the deviations with its index (from 0) and its values in
  /// SI units, one per channel in the order of NoiseAnalysis::axes (e.g. for a report's plot
  /// of the recording over time).
  std::function<void(std::size_t index, const double* values, std::size_t channels)> on_sample;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// A gap found in the timestamps.
struct TimestampGap {
  std::uint64_t line = 0;  ///< line of the first row after the gap
  double t_s = 0;          ///< time of the row before the gap [s]
  double length_s = 0;     ///< the step [s]
};

/// One axis' result, SI units.
struct AxisNoise {
  std::string name;   ///< "accel x", "gyro z"
  bool gyro = false;  ///< a gyroscope axis (rad/s) or an accelerometer axis (m/s²)
  std::string unit;   ///< "m/s^2" or "rad/s"
  noise::AllanCurve curve;
  NoiseFitSummary fit;
  double adev_1s = 0;  ///< σ(τ = 1 s), interpolated log-log on the curve [unit]
};

struct NoiseAnalysis {
  std::string source;
  std::uint64_t samples = 0;  ///< rows used
  double rate_hz = 0;         ///< mean rate used for τ [Hz]
  double duration_s = 0;      ///< sum of the stretches' spans [s]
  std::size_t segments = 1;   ///< stretches (gaps + 1 with split_gaps)
  std::vector<TimestampGap> gaps;
  std::vector<AxisNoise> axes;         ///< accel x, y, z then gyro x, y, z, those present
  std::size_t memory_bytes = 0;        ///< held for the cumulative sums
  std::vector<std::string> decisions;  ///< what was decided (units, rate, layout)
  std::vector<std::string> warnings;

  /// The fits' figures per axis (SI already), for the sensors the log holds.
  [[nodiscard]] models::MeasuredImuNoise imu_noise() const;
};

/// Reads `path` and characterises its noise. Throws InputError (malformed log, gap, unknown
/// units) or DataError (too short).
NoiseAnalysis analyze_still_log(const std::string& path, const NoiseAnalysisOptions& options);

/// The same from one file per sensor (`paths.accel` and/or `paths.gyro`, e.g. imu_tk's
/// `t x y z` files), streamed in step: they must hold the same samples with the same
/// timestamps, row by row.
NoiseAnalysis analyze_still_logs(const io::SplitPaths& paths, const NoiseAnalysisOptions& options);

/// The same from any row source (a bag, an in-memory log, a pair of files): what the two above
/// end in. `options.read` has already been applied by whoever opened `rows`.
NoiseAnalysis analyze_still_rows(io::RowSource& rows, const NoiseAnalysisOptions& options);

/// Curves and fits from an accumulator of `names.size()` SI channels (the in-memory path that
/// analyze_still_log ends with; tests and simulations use it directly).
std::vector<AxisNoise> analyze_channels(const noise::AllanAccumulator& acc, double rate_hz,
                                        const std::vector<std::string>& names,
                                        const std::vector<bool>& is_gyro,
                                        const noise::AllanOptions& allan = {},
                                        const NoiseFitOptions& fit = {});

/// The same from a bounded-memory accumulator (what analyze_still_log uses).
std::vector<AxisNoise> analyze_channels(const noise::StreamingAllan& acc, double rate_hz,
                                        const std::vector<std::string>& names,
                                        const std::vector<bool>& is_gyro,
                                        const noise::AllanOptions& allan = {},
                                        const NoiseFitOptions& fit = {});

/// σ at τ by log-log interpolation between the neighbouring points; 0 outside the curve.
double adev_at(const noise::AllanCurve& curve, double tau_s);

}  // namespace plumb::noise
