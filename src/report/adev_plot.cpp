#include "plumb/report/adev_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "report/adev_panel.hpp"
#include "report/svg_plot.hpp"

namespace plumb::report {

std::string adev_csv(const noise::NoiseAnalysis& a) {
  std::string out = "tau_s";
  for (const auto& ax : a.axes) {
    std::string n = ax.name;
    std::replace(n.begin(), n.end(), ' ', '_');
    out += fmt::format(",{0}_adev [{1}],{0}_lo [{1}],{0}_hi [{1}],{0}_clusters,{0}_fit [{1}]", n,
                       ax.unit);
  }
  out += '\n';
  // Every axis shares the cluster sizes; key the rows on m.
  std::map<std::size_t, std::vector<const noise::AllanPoint*>> rows;
  for (std::size_t c = 0; c < a.axes.size(); ++c)
    for (const auto& p : a.axes[c].curve.points) {
      auto& r = rows[p.m];
      r.resize(a.axes.size(), nullptr);
      r[c] = &p;
    }
  for (const auto& [m, pts] : rows) {
    double tau = 0;
    for (const auto* p : pts)
      if (p) tau = p->tau_s;
    out += fmt::format("{:.9g}", tau);
    for (std::size_t c = 0; c < pts.size(); ++c) {
      const auto* p = pts[c];
      if (!p) {
        out += ",,,,,";
        continue;
      }
      out += fmt::format(",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", p->adev, p->adev_lo, p->adev_hi,
                         p->clusters, a.axes[c].fit.fit.adev(p->tau_s));
    }
    out += '\n';
  }
  return out;
}

void draw_adev_panel(std::string& out, const std::vector<const noise::AxisNoise*>& axes,
                     const std::string& title, double x0, double y0, double w, double h,
                     bool read_offs) {
  double tmin = std::numeric_limits<double>::infinity(), tmax = 0;
  double smin = std::numeric_limits<double>::infinity(), smax = 0;
  for (const auto* a : axes)
    for (const auto& p : a->curve.points) {
      tmin = std::min(tmin, p.tau_s);
      tmax = std::max(tmax, p.tau_s);
      smin = std::min(smin, std::max(p.adev_lo, p.adev * 0.2));
      smax = std::max(smax, p.adev_hi);
    }
  if (!(tmax > 0) || !(smax > 0)) return;
  const double lx0 = std::floor(std::log10(tmin)), lx1 = std::ceil(std::log10(tmax));
  const double ly0 = std::floor(std::log10(smin)), ly1 = std::ceil(std::log10(smax));
  svg::Panel panel(out, x0, y0, w, h);
  panel.x_range(std::pow(10.0, lx0), std::pow(10.0, std::max(lx1, lx0 + 1)), true);
  panel.y_range(std::pow(10.0, ly0), std::pow(10.0, std::max(ly1, ly0 + 1)), true);
  const std::string unit = axes.empty() ? "" : axes.front()->unit;
  panel.frame(title, "tau [s]", "Allan deviation [" + unit + "]");
  std::vector<svg::LegendEntry> legend;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const auto* a = axes[i];
    const std::string col(svg::axis_color(i));
    std::vector<double> tau, adev;
    for (const auto& p : a->curve.points) {
      panel.error_bar(p.tau_s, std::max(p.adev_lo, std::pow(10.0, ly0)), p.adev_hi, col);
      tau.push_back(p.tau_s);
      adev.push_back(p.adev);
    }
    panel.points(tau, adev, col, 2.5);
    std::vector<double> ft, fs;
    const int n = 120;
    for (int k = 0; k <= n; ++k) {
      ft.push_back(
          std::pow(10.0, std::log10(tmin) + (std::log10(tmax) - std::log10(tmin)) * k / n));
      fs.push_back(a->fit.fit.adev(ft.back()));
    }
    panel.line(ft, fs, col, 1.5, a->name + ": fitted model");
    legend.push_back({fmt::format("{}: N={:.3g}, B={:.3g}, K={:.3g}{}", a->name, a->fit.fit.white,
                                  a->fit.fit.bias_instability, a->fit.random_walk_reported,
                                  a->fit.random_walk_is_bound ? " (bound)" : ""),
                      col});
    if (!read_offs) continue;
    const auto& r = a->fit.read_off;
    auto mark = [&](double tau_s, const char* name, double value) {
      if (!(tau_s > 0)) return;
      const double s = noise::adev_at(a->curve, tau_s);
      if (!(s > 0)) return;
      out += fmt::format(
          "<circle class=\"data read-off\" cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"6\" fill=\"none\" "
          "stroke=\"{}\" stroke-width=\"1.5\"><title>{} read-off {}: {:.4g} {} at tau = {:.4g} "
          "s</title></circle>\n<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"10\" "
          "fill=\"{}\">{}</text>\n",
          panel.X(tau_s), panel.Y(s), col, a->name, name, value, a->unit, tau_s, panel.X(tau_s) + 7,
          panel.Y(s) - 7, col, name);
    };
    mark(r.white_tau_s, "N", r.white);
    mark(r.min_tau_s, "B", r.bias_instability);
    mark(r.rate_random_walk_tau_s, "K", r.rate_random_walk);
  }
  panel.legend(legend);
}

std::string adev_svg(const noise::NoiseAnalysis& a, const std::string& title) {
  std::vector<const noise::AxisNoise*> acc, gyr;
  for (const auto& ax : a.axes) (ax.gyro ? gyr : acc).push_back(&ax);
  const int panels = (acc.empty() ? 0 : 1) + (gyr.empty() ? 0 : 1);
  const double W = 820, ph = 380, top = 60, gap = 90;
  const double H = top + panels * ph + (panels - 1) * gap + 60;
  svg::Document doc("allan", W, H, true);
  doc.heading(title, 24);
  double y = top;
  if (!acc.empty()) {
    draw_adev_panel(doc.out(), acc,
                    "accelerometer (points: data with interval; lines: fitted model)", 90, y,
                    W - 120, ph, false);
    y += ph + gap;
  }
  if (!gyr.empty())
    draw_adev_panel(doc.out(), gyr, "gyroscope (points: data with interval; lines: fitted model)",
                    90, y, W - 120, ph, false);
  return doc.close();
}

}  // namespace plumb::report
