#include "report/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace plumb::svg {

std::string escape(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string label(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1e-3 && a < 1e6) {
    std::string s = fmt::format("{:.6f}", v);
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
    return s;
  }
  return fmt::format("{:.3g}", v);
}

std::string_view axis_color(std::size_t i) {
  static constexpr std::string_view kColors[] = {"#d62728", "#2ca02c", "#1f77b4"};
  return i < 3 ? kColors[i] : "#7f7f7f";
}

std::pair<double, double> padded_range(const std::vector<double>& values, double pad) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) return {0.0, 1.0};
  double span = hi - lo;
  if (!(span > 1e-12 * std::max(1.0, std::abs(hi)))) span = std::max(std::abs(hi) * 0.1, 1e-9);
  return {lo - pad * span, hi + pad * span};
}

double Scale::operator()(double v) const {
  const double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
  const double u = log ? std::log10(v) : v;
  return px_lo + (px_hi - px_lo) * (u - a) / (b - a);
}

std::vector<double> Scale::ticks(int target) const {
  std::vector<double> t;
  if (target <= 0) return t;
  if (log) {
    for (int e = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
         e <= static_cast<int>(std::floor(std::log10(hi) + 1e-9)); ++e)
      t.push_back(std::pow(10.0, e));
    return t;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
  return t;
}

Document::Document(std::string_view name, double width, double height, bool standalone)
    : width_(width) {
  if (standalone)
    out_ = fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
        "class=\"plot\" data-plot=\"{0}\" width=\"{1:.0f}\" height=\"{2:.0f}\" "
        "viewBox=\"0 0 {1:.0f} {2:.0f}\" font-family=\"sans-serif\">\n"
        "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        escape(name), width, height);
  else
    out_ = fmt::format(
        "<svg class=\"plot\" data-plot=\"{0}\" viewBox=\"0 0 {1:.0f} {2:.0f}\" "
        "style=\"max-width:{1:.0f}px\" font-family=\"sans-serif\">\n",
        escape(name), width, height);
}

void Document::heading(std::string_view text, double y) {
  out_ += fmt::format(
      "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n",
      width_ / 2, y, escape(text));
}

std::string Document::close() {
  out_ += "</svg>\n";
  return std::move(out_);
}

Panel::Panel(std::string& out, double x, double y, double width, double height)
    : out_(out), x0_(x), y0_(y), w_(width), h_(height) {
  x_ = {0, 1, x, x + width, false};
  y_ = {0, 1, y + height, y, false};
}

Panel& Panel::x_range(double lo, double hi, bool log) {
  x_.lo = lo, x_.hi = hi, x_.log = log;
  return *this;
}

Panel& Panel::y_range(double lo, double hi, bool log) {
  y_.lo = lo, y_.hi = hi, y_.log = log;
  return *this;
}

double Panel::cx(double v) const { return std::clamp(x_(v), x0_, x0_ + w_); }
double Panel::cy(double v) const { return std::clamp(y_(v), y0_, y0_ + h_); }

void Panel::frame(std::string_view title, std::string_view x_label, std::string_view y_label,
                  int x_ticks, int y_ticks) {
  auto grid_x = [&](double px, const char* stroke) {
    out_ += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\"/>\n", px,
        y0_, y0_ + h_, stroke);
  };
  auto grid_y = [&](double py, const char* stroke) {
    out_ += fmt::format(
        "<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"{3}\"/>\n", py,
        x0_, x0_ + w_, stroke);
  };
  auto minor = [](const Scale& s, auto&& draw) {
    if (!s.log) return;
    for (int e = static_cast<int>(std::floor(std::log10(s.lo)));
         e <= static_cast<int>(std::ceil(std::log10(s.hi))); ++e)
      for (int k = 2; k < 10; ++k) {
        const double v = k * std::pow(10.0, e);
        if (v > s.lo && v < s.hi) draw(s(v));
      }
  };
  minor(x_, [&](double px) { grid_x(px, "#eee"); });
  minor(y_, [&](double py) { grid_y(py, "#eee"); });
  auto tick_text = [](const Scale& s, double v) {
    return s.log ? fmt::format("1e{}", static_cast<int>(std::lround(std::log10(v)))) : label(v);
  };
  for (double v : x_.ticks(x_ticks)) {
    grid_x(x_(v), "#ddd");
    out_ += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n",
        x_(v), y0_ + h_ + 14, tick_text(x_, v));
  }
  for (double v : y_.ticks(y_ticks)) {
    grid_y(y_(v), "#ddd");
    out_ += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n", x0_ - 5,
        y_(v) + 4, tick_text(y_, v));
  }
  out_ += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"#333\"/>\n",
      x0_, y0_, w_, h_);
  if (!title.empty())
    out_ += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"13\" text-anchor=\"middle\" "
        "font-weight=\"bold\">{}</text>\n",
        x0_ + w_ / 2, y0_ - 8, escape(title));
  if (!x_label.empty())
    out_ += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"12\" text-anchor=\"middle\">{}</text>\n",
        x0_ + w_ / 2, y0_ + h_ + 30, escape(x_label));
  if (!y_label.empty())
    out_ += fmt::format(
        "<text x=\"{0:.1f}\" y=\"{1:.1f}\" font-size=\"12\" text-anchor=\"middle\" "
        "transform=\"rotate(-90 {0:.1f} {1:.1f})\">{2}</text>\n",
        x0_ - 52, y0_ + h_ / 2, escape(y_label));
}

void Panel::line(const std::vector<double>& x, const std::vector<double>& y, std::string_view color,
                 double stroke_width, std::string_view tooltip, bool dashed) {
  const std::size_t n = std::min(x.size(), y.size());
  std::string pts;
  pts.reserve(n * 14);
  auto flush = [&] {
    if (pts.empty()) return;
    out_ += fmt::format(
        "<polyline class=\"data\" points=\"{}\" fill=\"none\" stroke=\"{}\" "
        "stroke-width=\"{:g}\" stroke-linejoin=\"round\"{}>",
        pts, color, stroke_width, dashed ? " stroke-dasharray=\"5 3\"" : "");
    if (!tooltip.empty()) out_ += fmt::format("<title>{}</title>", escape(tooltip));
    out_ += "</polyline>\n";
    pts.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || (x_.log && !(x[i] > 0)) ||
        (y_.log && !(y[i] > 0))) {
      flush();
      continue;
    }
    fmt::format_to(std::back_inserter(pts), "{:.1f},{:.1f} ", cx(x[i]), cy(y[i]));
  }
  flush();
}

void Panel::points(const std::vector<double>& x, const std::vector<double>& y,
                   std::string_view color, double radius, const std::vector<std::string>& tips) {
  const std::size_t n = std::min(x.size(), y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    out_ += fmt::format("<circle class=\"data\" cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:g}\" fill=\"{}\"",
                        cx(x[i]), cy(y[i]), radius, color);
    if (i < tips.size())
      out_ += fmt::format("><title>{}</title></circle>\n", escape(tips[i]));
    else
      out_ += "/>\n";
  }
}

void Panel::dots(const std::vector<double>& x, const std::vector<double>& y, std::string_view color,
                 double size, double opacity) {
  const std::size_t n = std::min(x.size(), y.size());
  std::string d;
  d.reserve(n * 14);
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i]))
      fmt::format_to(std::back_inserter(d), "M{:.1f} {:.1f}h0", cx(x[i]), cy(y[i]));
  if (d.empty()) return;
  out_ += fmt::format(
      "<path class=\"data\" d=\"{}\" stroke=\"{}\" stroke-width=\"{:g}\" "
      "stroke-linecap=\"round\" stroke-opacity=\"{:g}\" fill=\"none\"/>\n",
      d, color, size, opacity);
}

void Panel::band(double x0, double x1, std::string_view fill, double opacity, std::string_view text,
                 std::string_view tooltip) {
  const double a = cx(x0), b = cx(x1);
  out_ += fmt::format(
      "<rect class=\"data\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{:.1f}\" "
      "fill=\"{}\" fill-opacity=\"{:g}\">",
      a, y0_, std::max(b - a, 0.5), h_, fill, opacity);
  if (!tooltip.empty()) out_ += fmt::format("<title>{}</title>", escape(tooltip));
  out_ += "</rect>\n";
  if (!text.empty())
    out_ += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"9\" text-anchor=\"middle\" "
        "fill=\"#555\">{}</text>\n",
        (a + b) / 2, y0_ + 10, escape(text));
}

void Panel::box(double x0, double y0, double x1, double y1, std::string_view fill,
                std::string_view tooltip, double opacity) {
  const double a = cx(std::min(x0, x1)), b = cx(std::max(x0, x1));
  const double top = std::min(cy(y0), cy(y1)), bottom = std::max(cy(y0), cy(y1));
  out_ += fmt::format(
      "<rect class=\"data\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
      "fill=\"{}\" fill-opacity=\"{:g}\">",
      a, top, std::max(b - a, 0.5), std::max(bottom - top, 0.5), fill, opacity);
  if (!tooltip.empty()) out_ += fmt::format("<title>{}</title>", escape(tooltip));
  out_ += "</rect>\n";
}

void Panel::guide_y(double y, std::string_view color, bool dashed) {
  if (!std::isfinite(y) || y_(y) < y0_ || y_(y) > y0_ + h_) return;
  out_ += fmt::format(
      "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\"{}/>\n", x0_,
      y_(y), x0_ + w_, y_(y), color, dashed ? " stroke-dasharray=\"4 3\"" : "");
}

void Panel::error_bar(double x, double y_lo, double y_hi, std::string_view color) {
  out_ += fmt::format(
      "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\" "
      "stroke-opacity=\"0.5\"/>\n",
      cx(x), cy(y_lo), cy(y_hi), color);
}

void Panel::text(double x, double y, std::string_view s, int size, std::string_view anchor,
                 std::string_view color) {
  out_ += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"{}\" fill=\"{}\">{}</text>\n",
      X(x), Y(y), size, anchor, color, escape(s));
}

void Panel::legend(const std::vector<LegendEntry>& entries, Place place) {
  double x = place == Place::kInsideLeft     ? x0_ + 10
             : place == Place::kInsideRight  ? x0_ + w_ - 190
             : place == Place::kOutsideRight ? x0_ + w_ + 10
                                             : x0_;
  double y = place == Place::kBelow ? y0_ + h_ + 50 : y0_ + 14;
  for (const auto& e : entries) {
    out_ += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"2.5\"{}/><text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\">{}</text>\n",
        x, y - 4, x + 16, y - 4, e.color, e.dashed ? " stroke-dasharray=\"4 2\"" : "", x + 21, y,
        escape(e.text));
    if (place == Place::kBelow)
      x += 40 + 6.2 * static_cast<double>(e.text.size());  // about the width of 11 px text
    else
      y += 15;
  }
}

}  // namespace plumb::svg
