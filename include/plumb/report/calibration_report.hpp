#pragma once
/// @file
/// Fills a report (html_report.hpp) from what `plumb calibrate` and `plumb noise` computed:
/// the log reduced to min/max envelopes, the poses, motions and magnetometer samples, the
/// parameters with their uncertainties, the warnings and decisions.

#include <cstddef>
#include <string>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/report/envelope.hpp"
#include "plumb/report/html_report.hpp"

namespace plumb::report {

struct ReportOptions {
  std::string command;  ///< the exact command line, shown in the report
  std::string version = PLUMB_VERSION;
  /// Points per time trace at most (min/max envelope, see envelope.hpp) [1].
  std::size_t max_points = 2000;
  /// Magnetometer samples drawn per projection at most (evenly thinned; each axis' extremes
  /// and the largest residuals are always kept) [1].
  std::size_t max_scatter_points = 3000;
  /// A grid direction farther than this from every pose is marked missing [deg].
  double coverage_radius_deg = 40.0;
  /// Subdivisions of the icosahedron the coverage is tested on (2: 162 directions) [1].
  int coverage_subdivisions = 2;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// The report of a calibration of `log`; any of the calibrations may be null (not run).
/// The report of a whole calibration (calib::calibrate's result).
ReportData calibration_report(const io::ImuLog& log, const calib::CalibrationResult& result,
                              const ReportOptions& options);

ReportData calibration_report(const io::ImuLog& log, const calib::AccelCalibration* accel,
                              const calib::GyroCalibration* gyro, const calib::MagCalibration* mag,
                              const ReportOptions& options);

/// The time series of a streamed still recording, collected sample by sample (hand add() to
/// noise::NoiseAnalysisOptions::on_sample): one envelope per channel, against sample index.
class StreamedTraces {
 public:
  explicit StreamedTraces(std::size_t max_points = 2000) : max_points_(max_points) {}
  /// Sample `index` with one value per channel (the channel count is fixed by the first call).
  void add(std::size_t index, const double* values, std::size_t channels);
  [[nodiscard]] const std::vector<EnvelopeDecimator>& channels() const { return channels_; }

 private:
  std::size_t max_points_;
  std::vector<EnvelopeDecimator> channels_;
};

/// The report of a noise analysis; with `traces` (channels in the order of analysis.axes)
/// the recording over time as well.
ReportData noise_report(const noise::NoiseAnalysis& analysis, const ReportOptions& options,
                        const StreamedTraces* traces = nullptr);

/// Unit vectors of `grid` farther than `radius_deg` from every one of `directions`.
std::vector<Eigen::Vector3d> uncovered_directions(const std::vector<Eigen::Vector3d>& directions,
                                                  const std::vector<Eigen::Vector3d>& grid,
                                                  double radius_deg);

}  // namespace plumb::report
