#include "plumb/report/track_report.hpp"

#include <fmt/format.h>

#include "plumb/core/units.hpp"

namespace plumb::report {

TrackTraces::TrackTraces(std::size_t max_points) : traces_(18, EnvelopeDecimator(max_points)) {}

void TrackTraces::add(const track::TrackState& s) {
  for (int c = 0; c < 6; ++c) {
    const bool gyro = c < 3;
    const double unit = gyro ? kDegPerRad : 1.0;
    const double b = (gyro ? s.gyro_bias[c] : s.accel_bias[c - 3]) * unit;
    const double sd = (gyro ? s.gyro_bias_sigma[c] : s.accel_bias_sigma[c - 3]) * unit;
    traces_[3 * c].add(s.t_s, b);
    traces_[3 * c + 1].add(s.t_s, b + 2 * sd);
    traces_[3 * c + 2].add(s.t_s, b - 2 * sd);
  }
}

namespace {

std::string axes(unsigned bits) {
  std::string s;
  for (int i = 0; i < 3; ++i)
    if (bits & (1u << i)) s += "xyz"[i];
  return s.empty() ? "none" : s;
}

ParameterTable bias_table(const track::TrackResult& r) {
  ParameterTable t;
  t.title = "Biases at the end of the log (calibrated side)";
  const auto& s = r.final_state;
  for (int i = 0; i < 3; ++i)
    t.rows.push_back({fmt::format("b_g {}", "xyz"[i]),
                      fmt::format("{:+.5f}", s.gyro_bias[i] * kDegPerRad),
                      fmt::format("{:.5f}", s.gyro_bias_sigma[i] * kDegPerRad), "deg/s"});
  for (int i = 0; i < 3; ++i)
    t.rows.push_back({fmt::format("b_a {}", "xyz"[i]), fmt::format("{:+.5f}", s.accel_bias[i]),
                      fmt::format("{:.5f}", s.accel_bias_sigma[i]), "m/s^2"});
  if (r.gyro_temperature)
    for (int i = 0; i < 3; ++i)
      t.rows.push_back({fmt::format("d b_g {} / dT", "xyz"[i]),
                        fmt::format("{:+.3e}", r.gyro_temperature->slope[i] * kDegPerRad),
                        fmt::format("{:.1e}", r.gyro_temperature->slope_sigma[i] * kDegPerRad),
                        "deg/s/K"});
  t.lines.push_back(fmt::format("observed: gyroscope {}, accelerometer {}", axes(r.observed_ever),
                                axes(r.observed_ever >> 3)));
  return t;
}

}  // namespace

ReportData track_report(const track::TrackResult& r, const TrackTraces& traces,
                        const std::string& source, const ReportOptions& options) {
  ReportData d;
  d.title = "plumb track: " + source;
  d.command = options.command;
  d.version = options.version;
  d.summary.push_back(fmt::format("{} samples over {:.1f} s; {} of {} blocks still", r.samples,
                                  r.final_state.t_s - r.start_t_s, r.still_blocks, r.blocks));
  d.warnings = r.warnings;
  LogSection log;
  log.t_begin_s = r.start_t_s;
  log.t_end_s = r.final_state.t_s;
  log.samples = r.samples;
  for (int c = 0; c < 6; ++c) {
    TimePlot p;
    p.title = fmt::format("{} bias {} with its 2-sigma band", c < 3 ? "gyroscope" : "accelerometer",
                          "xyz"[c % 3]);
    p.unit = c < 3 ? "deg/s" : "m/s^2";
    p.traces.push_back(traces.trace(c, 0).finish("bias"));
    p.traces.push_back(traces.trace(c, 1).finish("+2 sigma"));
    p.traces.push_back(traces.trace(c, 2).finish("-2 sigma"));
    log.plots.push_back(std::move(p));
  }
  d.log = std::move(log);
  d.parameters.push_back(bias_table(r));
  return d;
}

}  // namespace plumb::report
