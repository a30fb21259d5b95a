#include "plumb/report/history_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/history/store.hpp"

namespace plumb::report {
namespace {

std::string optional_figure(const std::optional<double>& v, const char* format) {
  return v ? fmt::format(fmt::runtime(format), *v) : std::string("-");
}

std::string temperature_text(const history::Recording& r) {
  if (!r.temp_min_c) return "-";
  return fmt::format("{:.1f}..{:.1f}", *r.temp_min_c, *r.temp_max_c);
}

std::string session_line(const history::Session& s) {
  const auto& r = s.recording;
  std::string line = fmt::format(
      "  {:>7}  {}  {:<28} {:<11}", s.id, history::utc_text(r.recorded_unix_s),
      r.log_name.size() > 28 ? "…" + r.log_name.substr(r.log_name.size() - 27) : r.log_name,
      temperature_text(r));
  if (s.refused) return line + " refused: " + s.reason;
  const auto& c = *s.calibration;
  std::optional<double> acc, gyr, mag;
  if (c.accelerometer && c.accelerometer->fit) acc = c.accelerometer->fit->rmse_after;
  if (c.gyroscope && c.gyroscope->fit) gyr = c.gyroscope->fit->residual_after_deg;
  if (c.magnetometer && c.magnetometer->fit) mag = c.magnetometer->fit->rmse_after;
  return line + fmt::format(" {:>10} {:>10} {:>9}", optional_figure(acc, "{:.3g}"),
                            optional_figure(gyr, "{:.3g}"), optional_figure(mag, "{:.3g}"));
}

// Each session's values of one group with their sigmas, one row a session.
std::string group_table(const history::DeviceHistory& h, const std::string& name) {
  std::string out;
  for (const auto& s : h.sessions) {
    const auto* g = s.group(name);
    if (!g) continue;
    if (out.empty()) {
      out = fmt::format("  {} [{}]\n  {:>7}", name, g->unit, "session");
      for (const auto& n : g->names) out += fmt::format("  {:>22}", n);
      out += "\n";
    }
    out += fmt::format("  {:>7}", s.id);
    const Eigen::VectorXd sigma = g->sigma();
    for (Eigen::Index k = 0; k < g->value.size(); ++k)
      out += fmt::format("  {:>11.6g} ± {:<8.2g}", g->value[k], sigma[k]);
    out += "\n";
  }
  return out;
}

std::string repeatability_text(const std::vector<history::GroupRepeatability>& groups,
                               const history::HistoryOptions& o) {
  if (groups.empty()) return "  repeatability: fewer than 2 calibrated sessions\n";
  std::string out = fmt::format(
      "  repeatability: chi-square of the sessions about their weighted mean (inconsistent "
      "below p = {:g})\n  {:<12} {:>8} {:>9} {:>4} {:>9}  {:<26} verdict\n",
      o.alpha, "group", "sessions", "chi2", "dof", "p", "scatter/predicted");
  for (const auto& g : groups) {
    std::string ratio;
    for (Eigen::Index k = 0; k < g.scatter.size() && k < 6; ++k)
      ratio += fmt::format("{}{:.2g}", k ? " " : "", g.scatter[k] / g.predicted[k]);
    if (g.scatter.size() > 6) ratio += " ..";
    out +=
        fmt::format("  {:<12} {:>8} {:>9.3g} {:>4} {:>9.2g}  {:<26} {}\n", g.group, g.sessions,
                    g.chi2, g.dof, g.p_value, ratio, g.consistent ? "consistent" : "INCONSISTENT");
  }
  return out;
}

std::string drift_text(const std::vector<history::SessionDrift>& drift) {
  if (drift.empty()) return "";
  std::string out = "  drift: each session against the weighted mean of the sessions before it\n";
  std::size_t flagged = 0;
  for (const auto& s : drift)
    for (const auto& g : s.groups) {
      if (!g.drifted) continue;
      ++flagged;
      std::string moved;
      for (const auto& m : g.moved)
        moved += fmt::format("{}{} {:+.3g} ({:+.1f} sigma)", moved.empty() ? "" : ", ", m.name,
                             m.change, m.z);
      out += fmt::format("  session {}: {} moved: {} [{}] (D = {:.1f} sigma, {} dof, p = {:.2g})\n",
                         s.session_id, g.group, moved, g.unit, g.mahalanobis, g.dof, g.p_value);
    }
  if (flagged == 0)
    out += fmt::format("  none of the {} later session{} drifted\n", drift.size(),
                       drift.size() == 1 ? "" : "s");
  return out;
}

}  // namespace

std::string device_history_text(const history::DeviceHistory& h,
                                const history::HistoryOptions& options) {
  std::size_t refused = 0;
  for (const auto& s : h.sessions) refused += s.refused;
  std::string out = fmt::format("device {}: {} session{}{}\n", h.device, h.sessions.size(),
                                h.sessions.size() == 1 ? "" : "s",
                                refused ? fmt::format(" ({} refused)", refused) : "");
  out += fmt::format("  {:>7}  {:<19}  {:<28} {:<11} {:>10} {:>10} {:>9}\n", "session",
                     "recorded (UTC)", "log", "temp [degC]", "accel rmse", "gyro [deg]", "mag [%]");
  for (const auto& s : h.sessions) out += session_line(s) + "\n";
  std::vector<std::string> names;
  for (const auto& s : h.sessions)
    for (const auto& g : s.groups)
      if (std::find(names.begin(), names.end(), g.name) == names.end()) names.push_back(g.name);
  for (const auto& n : names) out += group_table(h, n);
  out += repeatability_text(h.repeatability, options);
  out += drift_text(h.drift);
  return out;
}

std::string unit_spread_text(const std::vector<history::ParameterSpread>& spread,
                             std::size_t devices) {
  std::string out = fmt::format(
      "spread over {} device{} (each one's latest calibrated session)\n  {:<12} {:<6} {:<10} "
      "{:>7} {:>11} {:>10} {:>11} {:>11} {:>12}\n",
      devices, devices == 1 ? "" : "s", "group", "name", "unit", "devices", "mean", "sd", "min",
      "max", "median sigma");
  for (const auto& p : spread)
    out += fmt::format(
        "  {:<12} {:<6} {:<10} {:>7} {:>11.5g} {:>10.3g} {:>11.5g} {:>11.5g} {:>12.3g}\n", p.group,
        p.name, p.unit, p.devices, p.mean, p.sd, p.min, p.max, p.median_sigma);
  return out;
}

}  // namespace plumb::report
