#include "plumb/report/html_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "plumb/io/atomic_file.hpp"
#include "report/adev_panel.hpp"
#include "report/svg_plot.hpp"

namespace plumb::report {
namespace {

using svg::escape;

constexpr const char* kBefore = "#9a9a9a";
constexpr const char* kAfter = "#1f5fb4";
constexpr const char* kMissing = "#d62728";
constexpr double kWidth = 960;  // width of the wide plots [px]

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 0 auto; max-width: 1000px; padding: 12px 20px;
       color: #222; background: #fff; }
h1 { font-size: 1.4em; margin-bottom: 4px; }
h2 { font-size: 1.15em; margin-top: 28px; border-bottom: 1px solid #ccc; }
pre { background: #f4f4f4; padding: 6px 8px; overflow-x: auto; font-size: 0.9em; }
pre#command { white-space: pre-wrap; word-break: break-all; }
.warn { background: #fff3cd; border: 1px solid #e0b000; padding: 6px 10px; margin: 4px 0; }
.ok { color: #2a7a2a; }
figure { margin: 8px 0 18px 0; }
figcaption { font-size: 0.88em; color: #444; }
svg.plot { width: 100%; height: auto; display: block; background: #fff; }
table { border-collapse: collapse; margin: 6px 0 12px 0; font-size: 0.9em; }
td, th { border-bottom: 1px solid #e4e4e4; padding: 2px 10px; text-align: left; }
td.num { text-align: right; font-family: monospace; }
.grid3 { display: flex; gap: 6px; }
)";

// Histogram counts of `v` over `bins` equal bins spanning [lo, hi].
std::vector<int> histogram(const std::vector<double>& v, double lo, double hi, int bins) {
  std::vector<int> h(static_cast<std::size_t>(bins), 0);
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    int b = static_cast<int>(std::floor((x - lo) / (hi - lo) * bins));
    h[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))]++;
  }
  return h;
}

// Pose numbers above the bands: once per pose, at the middle of its span, on a second row
// when the first has no room (poses held briefly lie close together), left out when neither
// has (hours of poses).
void pose_labels(std::string& out, const svg::Panel& panel, const std::vector<StillSpan>& still) {
  std::vector<std::pair<double, double>> spans;  // per pose number: first begin, last end
  for (const auto& st : still) {
    if (st.pose <= 0) continue;
    if (spans.size() < static_cast<std::size_t>(st.pose))
      spans.resize(static_cast<std::size_t>(st.pose), {NAN, NAN});
    auto& sp = spans[static_cast<std::size_t>(st.pose - 1)];
    sp.first = std::isnan(sp.first) ? st.t_begin_s : std::min(sp.first, st.t_begin_s);
    sp.second = std::isnan(sp.second) ? st.t_end_s : std::max(sp.second, st.t_end_s);
  }
  double last[2] = {-1e9, -1e9};
  for (std::size_t i = 0; i < spans.size(); ++i) {
    if (std::isnan(spans[i].first)) continue;
    const double x = panel.X(0.5 * (spans[i].first + spans[i].second));
    const std::string text = std::to_string(i + 1);
    const double half = 3.2 * static_cast<double>(text.size()) + 2;
    const int row = x - half > last[0] ? 0 : x - half > last[1] ? 1 : -1;
    if (row < 0) continue;  // no room: the band's tooltip still names the pose
    last[row] = x + half;
    out += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"9\" text-anchor=\"middle\" "
        "fill=\"#333\">{}</text>\n",
        x, panel.top() + 10 + 10 * row, text);
  }
}

std::string time_plots(const LogSection& s) {
  const double ph = 200, top = 30, gap = 62, left = 80;
  const double H = top + s.plots.size() * (ph + gap);
  svg::Document doc("log", kWidth, H);
  double y = top;
  for (std::size_t i = 0; i < s.plots.size(); ++i) {
    const auto& p = s.plots[i];
    std::vector<double> all;
    for (const auto& tr : p.traces) all.insert(all.end(), tr.value.begin(), tr.value.end());
    // Room above the data for the pose numbers.
    const auto [lo, hi0] = svg::padded_range(all, 0.04);
    const double hi = s.still.empty() ? hi0 : hi0 + 0.12 * (hi0 - lo);
    svg::Panel panel(doc.out(), left, y, kWidth - left - 60, ph);
    const double t1 = s.t_end_s > s.t_begin_s ? s.t_end_s : s.t_begin_s + 1;
    panel.x_range(s.t_begin_s, t1).y_range(lo, hi);
    panel.frame(p.title, i + 1 == s.plots.size() ? s.time_label : "", "[" + p.unit + "]");
    for (const auto& st : s.still)
      panel.band(st.t_begin_s, st.t_end_s, "#2ca02c", 0.13, "",
                 fmt::format("pose {}: {:.2f} – {:.2f} s", st.pose, st.t_begin_s, st.t_end_s));
    pose_labels(doc.out(), panel, s.still);
    std::vector<svg::LegendEntry> legend;
    for (std::size_t k = 0; k < p.traces.size(); ++k) {
      const std::string col(svg::axis_color(k));
      panel.line(p.traces[k].t_s, p.traces[k].value, col, 1.0, p.title + " " + p.traces[k].name);
      legend.push_back({p.traces[k].name, col});
    }
    panel.legend(legend, svg::Panel::Place::kOutsideRight);
    y += ph + gap;
  }
  return doc.close();
}

std::string pose_plots(const PoseResidualSection& s) {
  svg::Document doc("pose-residuals", kWidth, 345);
  const double n = static_cast<double>(s.after.size());
  std::vector<double> idx, all = s.before;
  all.insert(all.end(), s.after.begin(), s.after.end());
  all.push_back(0);
  for (std::size_t i = 0; i < s.after.size(); ++i) idx.push_back(static_cast<double>(i + 1));
  const auto [lo, hi] = svg::padded_range(all, 0.08);
  svg::Panel a(doc.out(), 80, 30, 520, 250);
  a.x_range(0.3, n + 0.7).y_range(lo, hi);
  a.frame("|a| − g per pose", "pose", "|a| − g [" + s.unit + "]", std::min(10, int(n)));
  a.guide_y(0);
  std::vector<std::string> tips;
  for (std::size_t i = 0; i < s.after.size(); ++i)
    tips.push_back(fmt::format("pose {}: before {:.6g}, after {:.6g} {}", i + 1,
                               i < s.before.size() ? s.before[i] : NAN, s.after[i], s.unit));
  a.points(idx, s.before, kBefore, 3.5, tips);
  a.points(idx, s.after, kAfter, 3.5, tips);
  a.legend({{fmt::format("before ({}): RMSE {:.3g}", s.before_model, s.rmse_before), kBefore},
            {fmt::format("after: RMSE {:.3g}", s.rmse_after), kAfter}},
           svg::Panel::Place::kBelow);
  // Histogram of the residuals after, on a scale of its own.
  const int bins = std::clamp(static_cast<int>(std::lround(std::sqrt(n) * 1.5)), 5, 30);
  auto [hlo, hhi] = svg::padded_range(s.after, 0.02);
  const double m = std::max(std::abs(hlo), std::abs(hhi));
  hlo = -m, hhi = m;
  const auto h = histogram(s.after, hlo, hhi, bins);
  const int hmax = std::max(1, *std::max_element(h.begin(), h.end()));
  svg::Panel b(doc.out(), 680, 30, 260, 250);
  b.x_range(hlo, hhi).y_range(0, hmax * 1.1);
  b.frame("histogram of |a| − g after", "[" + s.unit + "]", "poses", 4, std::min(hmax, 6));
  for (int k = 0; k < bins; ++k) {
    if (h[k] == 0) continue;
    const double x0 = hlo + (hhi - hlo) * k / bins, x1 = hlo + (hhi - hlo) * (k + 1) / bins;
    b.box(x0, 0, x1, h[k], kAfter,
          fmt::format("{} poses in [{:.3g}, {:.3g}] {}", h[k], x0, x1, s.unit), 0.8);
  }
  return doc.close();
}

// Lambert azimuthal equal-area projection of a unit vector onto the disk of its hemisphere
// (radius 1 at the equator), x to the right and y up in both disks.
Eigen::Vector2d lambert(const Eigen::Vector3d& u) {
  const double r = std::sqrt(std::max(0.0, 1.0 - std::abs(u.z())));
  const double h = std::hypot(u.x(), u.y());
  if (h < 1e-12) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(u.x(), u.y()) * (r / h);
}

std::string coverage_plot(const CoverageSection& s) {
  svg::Document doc("coverage", kWidth, 420);
  for (int hemi = 0; hemi < 2; ++hemi) {
    const double sign = hemi == 0 ? 1.0 : -1.0;
    svg::Panel p(doc.out(), 80 + hemi * 460, 40, 340, 340);
    p.x_range(-1.12, 1.12).y_range(-1.12, 1.12);
    p.frame(hemi == 0 ? "upper hemisphere: +z up (z > 0)" : "lower hemisphere: −z up (z < 0)", "",
            "", 0, 0);
    auto& o = doc.out();
    for (double elev : {0.0, 30.0, 60.0}) {
      const double r = std::sqrt(1.0 - std::sin(elev / 57.29577951308232));
      o += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"none\" stroke=\"{}\"/>\n",
          p.X(0), p.Y(0), p.X(r) - p.X(0), elev == 0 ? "#333" : "#ccc");
    }
    p.text(1.06, 0.02, "+x", 11, "start");
    p.text(0.0, 1.05, "+y", 11, "middle");
    std::vector<double> mx, my, px, py;
    std::vector<std::string> tips;
    for (const auto& g : s.missing)
      if (sign * g.z() > 0 || (g.z() == 0 && hemi == 0)) {
        const auto q = lambert(g);
        mx.push_back(q.x());
        my.push_back(q.y());
        tips.push_back(fmt::format("no pose within {:g}° of ({:.2f}, {:.2f}, {:.2f})", s.radius_deg,
                                   g.x(), g.y(), g.z()));
      }
    for (std::size_t i = 0; i < mx.size(); ++i)
      p.box(mx[i] - 0.05, my[i] - 0.05, mx[i] + 0.05, my[i] + 0.05, kMissing, tips[i], 0.55);
    tips.clear();
    // Poses in nearly the same orientation share one label: "4, 20, 31".
    std::vector<std::pair<Eigen::Vector2d, std::string>> labels;
    for (std::size_t i = 0; i < s.up.size(); ++i) {
      const auto& u = s.up[i];
      if (!(sign * u.z() > 0 || (u.z() == 0 && hemi == 0))) continue;
      const auto q = lambert(u);
      px.push_back(q.x());
      py.push_back(q.y());
      tips.push_back(
          fmt::format("pose {}: up = ({:.3f}, {:.3f}, {:.3f})", i + 1, u.x(), u.y(), u.z()));
      auto near = std::find_if(labels.begin(), labels.end(),
                               [&](const auto& l) { return (l.first - q).norm() < 0.08; });
      if (near == labels.end())
        labels.emplace_back(q, std::to_string(i + 1));
      else
        near->second += ", " + std::to_string(i + 1);
    }
    // With many poses the numbers would cover the sphere; the tooltips keep them.
    if (s.up.size() <= 80)
      for (const auto& [q, text] : labels)
        p.text(q.x() + (q.x() > 0.6 ? -0.035 : 0.035), q.y() + 0.03, text, 9,
               q.x() > 0.6 ? "end" : "start", "#333");
    p.points(px, py, kAfter, 4, tips);
  }
  return doc.close();
}

std::string motion_plot(const MotionSection& s) {
  svg::Document doc("motions", kWidth, 320);
  std::vector<double> idx, all;
  for (std::size_t i = 0; i < s.after_deg.size(); ++i) idx.push_back(static_cast<double>(i + 1));
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const auto* v : {&s.before_deg, &s.after_deg})
    for (double x : *v)
      if (x > 0) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(hi > 0)) lo = 1e-3, hi = 1;
  svg::Panel p(doc.out(), 80, 30, kWidth - 100, 220);
  const double n = static_cast<double>(idx.size());
  p.x_range(0.3, n + 0.7)
      .y_range(std::pow(10, std::floor(std::log10(lo))),
               std::pow(10, std::ceil(std::log10(hi * 1.01))), true);
  p.frame("gravity-prediction error per motion", "motion", "error [deg]", std::min(12, int(n)));
  std::vector<std::string> tips;
  std::vector<double> ux, ub, ua, lx, lb, la;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::string tip =
        fmt::format("motion {} (poses {}): before {:.4g} deg, after {:.4g} deg{}", i + 1,
                    s.labels[i], s.before_deg[i], s.after_deg[i], s.used[i] ? "" : " (left out)");
    tips.push_back(tip);
    (s.used[i] ? ux : lx).push_back(idx[i]);
    (s.used[i] ? ub : lb).push_back(s.before_deg[i]);
    (s.used[i] ? ua : la).push_back(s.after_deg[i]);
  }
  p.line(idx, s.before_deg, kBefore, 0.8);
  p.line(idx, s.after_deg, kAfter, 0.8);
  p.points(ux, ub, kBefore, 3.5);
  p.points(ux, ua, kAfter, 3.5);
  p.points(lx, lb, kMissing, 3.5);
  p.points(lx, la, kMissing, 3.5);
  // Invisible wide targets carry the tooltips of every motion.
  auto& o = doc.out();
  for (std::size_t i = 0; i < idx.size(); ++i)
    o += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"transparent\">"
        "<title>{}</title></rect>\n",
        p.X(idx[i] - 0.5), p.top(), p.X(1.5) - p.X(0.5), p.height(), escape(tips[i]));
  std::vector<svg::LegendEntry> legend = {
      {fmt::format("before ({}): RMS {:.3g} deg", s.before_model, s.rms_before_deg), kBefore},
      {fmt::format("after: RMS {:.3g} deg", s.rms_after_deg), kAfter}};
  if (!lx.empty()) legend.push_back({"left out of the fit", kMissing});
  p.legend(legend, svg::Panel::Place::kBelow);
  return doc.close();
}

std::string mag_plots(const MagSection& s) {
  // Before on the first row, after on the second: drawn over each other the after samples
  // would hide the before ones wherever the soft iron is mild.
  svg::Document doc("magnetometer", kWidth, 960);
  double m = 1.15;
  for (const auto* set : {&s.before, &s.after})
    for (const auto& v : *set) m = std::max(m, v.cwiseAbs().maxCoeff() * 1.03);
  const char* names[] = {"x", "y", "z"};
  for (int which = 0; which < 2; ++which) {
    const auto& set = which == 0 ? s.before : s.after;
    for (int k = 0; k < 3; ++k) {
      const int a = k, b = (k + 1) % 3;
      svg::Panel p(doc.out(), 70 + k * 320, 30 + which * 330, 250, 250);
      p.x_range(-m, m).y_range(-m, m);
      p.frame(fmt::format("{}: {}–{}", which == 0 ? "before" : "after", names[a], names[b]),
              names[a], names[b], 4, 4);
      doc.out() += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"none\" stroke=\"#555\" "
          "stroke-dasharray=\"4 3\"/>\n",
          p.X(0), p.Y(0), p.X(1) - p.X(0));
      std::vector<double> x, y;
      x.reserve(set.size());
      y.reserve(set.size());
      for (const auto& v : set) x.push_back(v[a]), y.push_back(v[b]);
      p.dots(x, y, which == 0 ? kBefore : kAfter, 2.2, 0.7);
    }
  }
  svg::Panel n(doc.out(), 80, 690, kWidth - 100, 200);
  std::vector<double> all = s.norm_before.value, t = s.norm_before.t_s;
  all.insert(all.end(), s.norm_after.value.begin(), s.norm_after.value.end());
  all.push_back(1.0);
  const auto [lo, hi] = svg::padded_range(all, 0.05);
  const auto [t0, t1] = svg::padded_range(t, 0.0);
  n.x_range(t0, t1).y_range(lo, hi);
  n.frame("|m| over time (1 = the field norm)", "time [s]", "|m| [1]");
  n.guide_y(1.0);
  n.line(s.norm_before.t_s, s.norm_before.value, kBefore, 1.0, "|m| " + s.norm_before.name);
  n.line(s.norm_after.t_s, s.norm_after.value, kAfter, 1.0, "|m| after");
  n.legend({{s.norm_before.name, kBefore}, {s.norm_after.name, kAfter}}, svg::Panel::Place::kBelow);
  return doc.close();
}

std::string allan_plot(const AllanSection& s) {
  std::vector<const noise::AxisNoise*> acc, gyr;
  for (const auto& ax : s.axes) (ax.gyro ? gyr : acc).push_back(&ax);
  const int panels = (acc.empty() ? 0 : 1) + (gyr.empty() ? 0 : 1);
  const double ph = 380, top = 40, gap = 80;
  svg::Document doc("allan", kWidth, top + panels * (ph + gap));
  double y = top;
  for (const auto* group : {&acc, &gyr}) {
    if (group->empty()) continue;
    report::draw_adev_panel(doc.out(), *group, group == &acc ? "accelerometer" : "gyroscope", 90, y,
                            kWidth - 120, ph, true);
    y += ph + gap;
  }
  return doc.close();
}

void figure(std::string& out, const std::string& id, const std::string& svg_text,
            const std::string& caption) {
  out += fmt::format("<figure id=\"{}\">\n{}<figcaption>{}</figcaption>\n</figure>\n", id, svg_text,
                     caption);
}

void table(std::string& out, const ParameterTable& t) {
  out += fmt::format(
      "<h3>{}</h3>\n<table>\n<tr><th>parameter</th><th>value</th><th>1σ</th>"
      "<th>unit</th></tr>\n",
      escape(t.title));
  for (const auto& r : t.rows)
    out += fmt::format(
        "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>\n",
        escape(r.name), escape(r.value), r.sigma.empty() ? "" : "± " + escape(r.sigma),
        escape(r.unit));
  out += "</table>\n";
  if (!t.lines.empty()) {
    out += "<pre>";
    for (const auto& l : t.lines) out += escape(l) + "\n";
    out += "</pre>\n";
  }
}

}  // namespace

std::string render_html(const ReportData& d) {
  std::string o;
  o.reserve(1 << 20);
  o += fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"generator\" content=\"plumb {}\">\n<title>{}</title>\n<style>{}</style>\n"
      "</head>\n<body>\n<h1>{}</h1>\n<p>plumb {}</p>\n<pre id=\"command\">{}</pre>\n<ul>\n",
      escape(d.version), escape(d.title), kStyle, escape(d.title), escape(d.version),
      escape(d.command));
  for (const auto& s : d.summary) o += "<li>" + escape(s) + "</li>\n";
  o += "</ul>\n<h2>Warnings</h2>\n<div id=\"warnings\">\n";
  if (d.warnings.empty()) o += "<p class=\"ok\">none</p>\n";
  for (const auto& w : d.warnings) o += "<div class=\"warn\">" + escape(w) + "</div>\n";
  o += "</div>\n";
  if (d.log && !d.log->plots.empty()) {
    o += "<h2>The log over time</h2>\n";
    figure(o, "fig-log", time_plots(*d.log),
           fmt::format("Readings over time ({} samples; each trace is drawn through the minimum "
                       "and maximum of consecutive stretches of samples, so no spike is lost). {}",
                       d.log->samples,
                       d.log->still.empty()
                           ? "The whole recording is taken as still."
                           : fmt::format("Green bands: the {} still intervals the detector "
                                         "found, numbered by pose.",
                                         d.log->still.size())));
  }
  if (d.poses) {
    o += "<h2>Accelerometer: |a| − g per pose</h2>\n";
    figure(o, "fig-poses", pose_plots(*d.poses),
           fmt::format("Every pose should read |g| after calibration. Grey: before ({}); blue: "
                       "after. Right: the residuals after, on their own scale.",
                       escape(d.poses->before_model)));
  }
  if (d.coverage) {
    o += "<h2>Pose coverage</h2>\n";
    std::string missing =
        d.coverage->missing.empty()
            ? std::string("Every direction has a pose within ") +
                  svg::label(d.coverage->radius_deg) + "°."
            : fmt::format("Red squares: {} of {} directions with no pose within {:g}°.",
                          d.coverage->missing.size(), d.coverage->grid_directions,
                          d.coverage->radius_deg);
    if (!d.coverage->missing_named.empty()) {
      missing += " Missing orientations:";
      for (const auto& m : d.coverage->missing_named) missing += " " + m + ";";
    }
    figure(o, "fig-coverage", coverage_plot(*d.coverage),
           "The up direction (calibrated specific force) of every pose in the sensor frame, "
           "equal-area projection of each hemisphere (circles at 0°, 30° and 60° elevation). " +
               escape(missing));
  }
  if (d.motions) {
    o += "<h2>Gyroscope: error per motion</h2>\n";
    figure(o, "fig-motions", motion_plot(*d.motions),
           "Angle between the gravity direction after each motion and the one the integrated "
           "gyroscope predicts from the pose before (log scale).");
  }
  if (d.mag) {
    o += "<h2>Magnetometer</h2>\n";
    figure(o, "fig-mag", mag_plots(*d.mag),
           fmt::format(
               "Samples scaled to the unit sphere (dashed): top row before ({}{}), bottom "
               "row after the calibration{}; {} of {} samples drawn (each axis' extremes and the "
               "worst residuals always).",
               escape(d.mag->before_model),
               d.mag->after_in_accel_frame ? ", in the magnetometer's own axes" : "",
               d.mag->after_in_accel_frame ? ", in the accelerometer's axes" : "",
               d.mag->after.size(), d.mag->samples));
  }
  if (d.allan) {
    o += "<h2>Allan deviation</h2>\n";
    figure(o, "fig-allan", allan_plot(*d.allan),
           "Points: the overlapping Allan deviation with its confidence interval; lines: the "
           "fitted noise model; rings: the slope-line read-offs (N at slope −1/2, B at the "
           "minimum, K at slope +1/2).");
  }
  if (!d.parameters.empty()) {
    o += "<h2>Parameters</h2>\n";
    for (const auto& t : d.parameters) table(o, t);
  }
  if (!d.notes.empty()) {
    o += "<h2>Decisions</h2>\n<ul>\n";
    for (const auto& n : d.notes) o += "<li>" + escape(n) + "</li>\n";
    o += "</ul>\n";
  }
  o += "</body>\n</html>\n";
  return o;
}

void write_html_report(const std::string& path, const ReportData& data,
                       const std::vector<std::string>& inputs) {
  io::AtomicFile f(path, inputs);
  f.write(render_html(data));
  f.commit();
}

}  // namespace plumb::report
