#include "plumb/export/adev_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace plumb::exporters {

std::string adev_csv(const calib::NoiseAnalysis& a) {
  std::string out = "tau_s";
  for (const auto& ax : a.axes) {
    std::string n = ax.name;
    std::replace(n.begin(), n.end(), ' ', '_');
    out += fmt::format(",{0}_adev [{1}],{0}_lo [{1}],{0}_hi [{1}],{0}_clusters,{0}_fit [{1}]", n,
                       ax.unit);
  }
  out += '\n';
  // Every axis shares the cluster sizes; key the rows on m.
  std::map<std::size_t, std::vector<const signal::AllanPoint*>> rows;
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

namespace {

const char* kColors[] = {"#d62728", "#2ca02c", "#1f77b4"};

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

// One log-log panel at (x0, y0) of size w × h for the axes of one sensor.
void panel(std::string& out, const std::vector<const calib::AxisNoise*>& axes,
           const std::string& title, double x0, double y0, double w, double h) {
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
  const double dx = std::max(lx1 - lx0, 1.0), dy = std::max(ly1 - ly0, 1.0);
  auto X = [&](double t) { return x0 + w * (std::log10(t) - lx0) / dx; };
  auto Y = [&](double s) { return y0 + h - h * (std::log10(s) - ly0) / dy; };
  out += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"#333\"/>\n",
      x0, y0, w, h);
  out += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n",
      x0 + w / 2, y0 - 10, escape(title));
  for (int e = static_cast<int>(lx0); e <= static_cast<int>(lx0 + dx); ++e) {
    const double x = X(std::pow(10.0, e));
    out += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ccc\"/>\n"
        "<text x=\"{0:.1f}\" y=\"{3:.1f}\" font-size=\"12\" text-anchor=\"middle\">1e{4}</text>\n",
        x, y0, y0 + h, y0 + h + 16, e);
    for (int k = 2; k < 10 && e < static_cast<int>(lx0 + dx); ++k) {
      const double xm = X(k * std::pow(10.0, e));
      out += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#eee\"/>\n",
          xm, y0, y0 + h);
    }
  }
  for (int e = static_cast<int>(ly0); e <= static_cast<int>(ly0 + dy); ++e) {
    const double y = Y(std::pow(10.0, e));
    out += fmt::format(
        "<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"#ccc\"/>\n"
        "<text x=\"{3:.1f}\" y=\"{4:.1f}\" font-size=\"12\" text-anchor=\"end\">1e{5}</text>\n",
        y, x0, x0 + w, x0 - 6, y + 4, e);
  }
  out += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"13\" text-anchor=\"middle\">tau [s]</text>\n",
      x0 + w / 2, y0 + h + 34);
  const std::string unit = axes.empty() ? "" : axes.front()->unit;
  out += fmt::format(
      "<text x=\"{0:.1f}\" y=\"{1:.1f}\" font-size=\"13\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 {0:.1f} {1:.1f})\">Allan deviation [{2}]</text>\n",
      x0 - 52, y0 + h / 2, escape(unit));
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const auto* a = axes[i];
    const char* col = kColors[i % 3];
    for (const auto& p : a->curve.points) {
      const double x = X(p.tau_s);
      out += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\" "
          "stroke-opacity=\"0.5\"/>\n<circle cx=\"{0:.1f}\" cy=\"{4:.1f}\" r=\"2.5\" "
          "fill=\"{3}\"/>\n",
          x, Y(std::max(p.adev_lo, std::pow(10.0, ly0))), Y(p.adev_hi), col, Y(p.adev));
    }
    std::string pts;
    const int n = 120;
    for (int k = 0; k <= n; ++k) {
      const double t =
          std::pow(10.0, std::log10(tmin) + (std::log10(tmax) - std::log10(tmin)) * k / n);
      const double s = a->fit.fit.adev(t);
      if (!(s > 0)) continue;
      const double y = std::clamp(Y(s), y0, y0 + h);
      pts += fmt::format("{:.1f},{:.1f} ", X(t), y);
    }
    out += fmt::format(
        "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"/>\n", pts, col);
    out += fmt::format(
        "<circle cx=\"{0:.1f}\" cy=\"{1:.1f}\" r=\"3\" fill=\"{2}\"/><text x=\"{3:.1f}\" "
        "y=\"{4:.1f}\" font-size=\"12\">{5}: N={6:.3g}, B={7:.3g}, K={8:.3g}{9}</text>\n",
        x0 + 14, y0 + 16 + 16 * i, col, x0 + 22, y0 + 20 + 16 * i, escape(a->name),
        a->fit.fit.white, a->fit.fit.bias_instability, a->fit.random_walk_reported,
        a->fit.random_walk_is_bound ? " (bound)" : "");
  }
}

}  // namespace

std::string adev_svg(const calib::NoiseAnalysis& a, const std::string& title) {
  std::vector<const calib::AxisNoise*> acc, gyr;
  for (const auto& ax : a.axes) (ax.gyro ? gyr : acc).push_back(&ax);
  const int panels = (acc.empty() ? 0 : 1) + (gyr.empty() ? 0 : 1);
  const double W = 820, ph = 380, top = 60, gap = 90;
  const double H = top + panels * ph + (panels - 1) * gap + 60;
  std::string out = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2:.0f}\" y=\"24\" font-size=\"16\" text-anchor=\"middle\">{3}</text>\n",
      W, H, W / 2, escape(title));
  double y = top;
  if (!acc.empty()) {
    panel(out, acc, "accelerometer (points: data with interval; lines: fitted model)", 90, y,
          W - 120, ph);
    y += ph + gap;
  }
  if (!gyr.empty())
    panel(out, gyr, "gyroscope (points: data with interval; lines: fitted model)", 90, y, W - 120,
          ph);
  out += "</svg>\n";
  return out;
}

}  // namespace plumb::exporters
