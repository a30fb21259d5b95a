#include "plumb/report/history_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "plumb/history/store.hpp"
#include "plumb/report/history_summary.hpp"

namespace plumb::report {
namespace {

constexpr double kDay = 86400.0;

// One plot a parameter: its value at each session and the band of ± 2 sigma about it.
void parameter_plots(const history::DeviceHistory& h, double t0, LogSection& section) {
  std::vector<std::string> names;
  for (const auto& s : h.sessions)
    for (const auto& g : s.groups)
      if (std::find(names.begin(), names.end(), g.name) == names.end()) names.push_back(g.name);
  for (const auto& name : names) {
    const history::ParameterGroup* first = nullptr;
    for (const auto& s : h.sessions)
      if (!first) first = s.group(name);
    for (std::size_t k = 0; k < first->names.size(); ++k) {
      TimePlot p;
      p.title = fmt::format("{}: {} {}", h.device, name, first->names[k]);
      p.unit = first->unit;
      Series value{"value", {}, {}}, hi{"+2 sigma", {}, {}}, lo{"-2 sigma", {}, {}};
      for (const auto& s : h.sessions) {
        const auto* g = s.group(name);
        if (!g || g->unit != first->unit || g->value.size() != first->value.size()) continue;
        const double t = (s.recording.recorded_unix_s - t0) / kDay, v = g->value[k];
        const double sigma = std::sqrt(std::max(0.0, g->covariance(k, k)));
        for (auto* tr : {&value, &hi, &lo}) tr->t_s.push_back(t);
        value.value.push_back(v);
        hi.value.push_back(v + 2 * sigma);
        lo.value.push_back(v - 2 * sigma);
      }
      p.traces = {value, hi, lo};
      section.plots.push_back(std::move(p));
    }
  }
}

ParameterTable repeatability_table(const history::DeviceHistory& h,
                                   const history::HistoryOptions& o) {
  ParameterTable t;
  t.title = fmt::format("{}: repeatability (inconsistent below p = {:g})", h.device, o.alpha);
  for (const auto& g : h.repeatability)
    t.rows.push_back(
        {g.group, fmt::format("chi2 {:.3g} on {} dof over {} sessions", g.chi2, g.dof, g.sessions),
         "",
         fmt::format("p = {:.2g}: {}", g.p_value, g.consistent ? "consistent" : "INCONSISTENT")});
  if (h.repeatability.empty()) t.lines.push_back("fewer than 2 calibrated sessions");
  return t;
}

void drift_warnings(const history::DeviceHistory& h, std::vector<std::string>& warnings) {
  for (const auto& s : h.drift)
    for (const auto& g : s.groups) {
      if (!g.drifted) continue;
      std::string moved;
      for (const auto& m : g.moved)
        moved += fmt::format("{}{} {:+.1f} sigma", moved.empty() ? "" : ", ", m.name, m.z);
      warnings.push_back(fmt::format("{} session {}: {} moved: {} (D = {:.1f} sigma, p = {:.2g})",
                                     h.device, s.session_id, g.group, moved, g.mahalanobis,
                                     g.p_value));
    }
}

}  // namespace

ReportData history_report(const std::vector<history::DeviceHistory>& devices,
                          const history::HistoryOptions& options, const std::string& store_path) {
  ReportData r;
  r.title = "plumb history: " + store_path;
  r.version = PLUMB_VERSION;
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  std::size_t sessions = 0;
  for (const auto& h : devices)
    for (const auto& s : h.sessions) {
      t0 = std::min(t0, s.recording.recorded_unix_s);
      t1 = std::max(t1, s.recording.recorded_unix_s);
      ++sessions;
    }
  r.summary.push_back(fmt::format("{} device{}, {} session{}, recorded {} to {} UTC",
                                  devices.size(), devices.size() == 1 ? "" : "s", sessions,
                                  sessions == 1 ? "" : "s", history::utc_text(t0),
                                  history::utc_text(t1)));
  LogSection section;
  section.t_begin_s = 0;
  section.t_end_s = std::max((t1 - t0) / kDay, 1.0);
  section.time_label = fmt::format("days since {} UTC", history::utc_text(t0));
  for (const auto& h : devices) {
    parameter_plots(h, t0, section);
    r.parameters.push_back(repeatability_table(h, options));
    drift_warnings(h, r.warnings);
  }
  if (!section.plots.empty()) r.log = std::move(section);
  return r;
}

}  // namespace plumb::report
