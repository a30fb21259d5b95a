#pragma once
/// @file
/// The report of `plumb track`: each bias component over time with its 2-sigma band (min/max
/// envelopes, collected as the filter runs in constant memory), the final biases with their
/// 1-sigma, what was observed, and the temperature lines.

#include <array>
#include <cstddef>

#include "plumb/models/imu_calibration.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/envelope.hpp"
#include "plumb/report/html_report.hpp"
#include "plumb/track/tracker.hpp"

namespace plumb::report {

/// The tracked biases and their bands, reduced for display as they stream by.
class TrackTraces {
 public:
  explicit TrackTraces(std::size_t max_points = 2000);
  /// Adds one estimate (times increasing).
  void add(const track::TrackState& state);
  /// Channel c (0..5: gyro x, y, z [deg/s], accel x, y, z [m/s²]), trace k (0 bias, 1 bias +
  /// 2σ, 2 bias − 2σ).
  [[nodiscard]] const EnvelopeDecimator& trace(int c, int k) const { return traces_[3 * c + k]; }

 private:
  std::vector<EnvelopeDecimator> traces_;
};

/// The report of a tracking run over `source`.
ReportData track_report(const track::TrackResult& result, const TrackTraces& traces,
                        const std::string& source, const ReportOptions& options);

}  // namespace plumb::report
