#pragma once
/// @file
/// The calibration report: one self-contained HTML file (inline SVG plots and CSS, no script,
/// font or link to fetch, so it opens offline in any browser) that shows what a calibration
/// or a noise analysis saw and found.
///
/// Data in, markup out: ReportData holds what to draw, already reduced for display (time
/// series as min/max envelopes, see envelope.hpp); calibration_report.hpp fills it from the
/// calibrators' results, and render_html() draws it. Every section is optional and drawn only
/// when present. Frames: vectors are in the sensor (accelerometer) frame unless a field says
/// otherwise.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "plumb/noise/noise_analysis.hpp"
#include "plumb/report/envelope.hpp"

namespace plumb::report {

/// A still interval to shade on the time plots.
struct StillSpan {
  double t_begin_s = 0, t_end_s = 0;  ///< [s]
  int pose = 0;                       ///< pose number (1-based) it belongs to; 0: unnumbered
};

/// One time plot: traces over time, sharing a unit.
struct TimePlot {
  std::string title;
  std::string unit;            ///< y axis unit, e.g. "counts"
  std::vector<Series> traces;  ///< x, y, z (coloured in that order), then others
};

/// The log over time with the still intervals the detector found.
struct LogSection {
  std::vector<TimePlot> plots;
  std::vector<StillSpan> still;
  double t_begin_s = 0, t_end_s = 0;  ///< span of the log [s]
  std::size_t samples = 0;            ///< samples in the log (before decimation)
  /// The time axis's label: t_s in another unit or from another origin (days of a history).
  std::string time_label = "time [s]";
};

/// |a| − g of every pose before and after the calibration (the seed's Figure 5.38).
struct PoseResidualSection {
  std::string unit;                        ///< of the residuals, e.g. "m/s^2"
  std::string before_model;                ///< what "before" means ("identity", "sphere fit")
  std::vector<double> before;              ///< per pose [unit]
  std::vector<double> after;               ///< per pose [unit]
  double rmse_before = 0, rmse_after = 0;  ///< [unit]
};

/// Gravity directions of the poses on the sphere, and the directions no pose came near.
struct CoverageSection {
  /// Unit "up" direction of each pose (the calibrated specific force, normalised).
  std::vector<Eigen::Vector3d> up;
  /// Grid directions farther than `radius_deg` from every pose (unit vectors).
  std::vector<Eigen::Vector3d> missing;
  double radius_deg = 40;                  ///< the distance that counts as covered [deg]
  std::size_t grid_directions = 0;         ///< directions of the grid tested
  std::vector<std::string> missing_named;  ///< the fit's missing orientations, e.g. "z near -g"
};

/// Gravity-prediction error of every motion between poses.
struct MotionSection {
  std::vector<std::string> labels;  ///< "3->4"
  std::vector<double> before_deg, after_deg;
  std::vector<bool> used;  ///< false: left out of the fit (drawn hollow)
  std::string before_model;
  double rms_before_deg = 0, rms_after_deg = 0;
};

/// Magnetometer samples before and after the calibration, both scaled to the unit sphere.
struct MagSection {
  std::vector<Eigen::Vector3d> before;  ///< raw, centred and scaled by a sphere fit [1]
  std::vector<Eigen::Vector3d> after;   ///< calibrated / field norm [1]
  Series norm_before, norm_after;       ///< |m| over time [1]
  std::string before_model = "sphere fit";
  std::size_t samples = 0;  ///< samples in the log (before thinning)
  /// The calibration is aligned: after is in the accelerometer's axes, before in the
  /// magnetometer's own.
  bool after_in_accel_frame = false;
};

/// Allan deviation of a still recording with the fitted model and the read-off points.
struct AllanSection {
  std::vector<noise::AxisNoise> axes;
};

/// One row of a parameter table.
struct ParameterRow {
  std::string name, value, sigma, unit;  ///< sigma empty when unknown
};

struct ParameterTable {
  std::string title;
  std::vector<ParameterRow> rows;
  std::vector<std::string> lines;  ///< free text under the table (equations)
};

/// Everything a report shows.
struct ReportData {
  std::string title;                  ///< e.g. "plumb calibrate: mylog.csv"
  std::string command;                ///< the exact command line
  std::string version;                ///< plumb's version
  std::vector<std::string> summary;   ///< one line each: log, rate, duration, poses
  std::vector<std::string> warnings;  ///< shown on top, highlighted
  std::vector<std::string> notes;     ///< decisions made on the way
  std::optional<LogSection> log;
  std::optional<PoseResidualSection> poses;
  std::optional<CoverageSection> coverage;
  std::optional<MotionSection> motions;
  std::optional<MagSection> mag;
  std::optional<AllanSection> allan;
  std::vector<ParameterTable> parameters;
};

/// The HTML document.
std::string render_html(const ReportData& data);

/// Renders and writes `path` atomically (never a half-written file; refuses to overwrite one
/// of `inputs`). Throws InputError when the file cannot be written.
void write_html_report(const std::string& path, const ReportData& data,
                       const std::vector<std::string>& inputs = {});

}  // namespace plumb::report
