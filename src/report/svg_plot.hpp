#pragma once
// A small kit for plots as SVG text, shared by the Allan deviation plot (export/adev_plot) and
// the HTML report (report/): scales, frames with ticks and grid, polylines, markers, bands,
// bars and legends. Everything is static markup: no scripts, fonts or links, so a plot opens
// offline and inside any HTML page.
//
// Every element that carries data (not frames, grid or labels) has class "data", so a test
// can count in a browser what each plot drew.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace plumb::svg {

/// `s` with &, <, > and " escaped for SVG and HTML text and attributes.
std::string escape(std::string_view s);

/// A value as a short label: "0.25", "16384", "1.5e-05".
std::string label(double v);

/// Colours for up to three axes (x, y, z), then grey.
std::string_view axis_color(std::size_t i);

/// Data range [lo, hi] of `values` (non-finite ones ignored) widened by `pad` of its span on
/// each side; a single value gets a span of its own. {0, 1} when there is no finite value.
std::pair<double, double> padded_range(const std::vector<double>& values, double pad = 0.05);

/// Maps data values to pixels along one direction, linear or log10.
struct Scale {
  double lo = 0, hi = 1;        ///< data range
  double px_lo = 0, px_hi = 1;  ///< pixels of lo and hi
  bool log = false;
  [[nodiscard]] double operator()(double v) const;
  /// Tick values: round numbers (1, 2, 5 × 10^k) about `target` of them, or decades for log.
  [[nodiscard]] std::vector<double> ticks(int target) const;
};

/// An open <svg> element written to a string; close() appends the end tag.
class Document {
 public:
  /// `name` becomes the data-plot attribute; `standalone` adds the XML prolog and namespace
  /// (for a .svg file) instead of sizing the plot to its container (inline in HTML).
  Document(std::string_view name, double width, double height, bool standalone = false);
  std::string& out() { return out_; }
  /// Title centred on top.
  void heading(std::string_view text, double y = 22);
  [[nodiscard]] std::string close();

 private:
  std::string out_;
  double width_;
};

/// One entry of a legend.
struct LegendEntry {
  std::string text;
  std::string color;
  bool dashed = false;
};

/// A rectangle of a Document with data coordinates of its own.
class Panel {
 public:
  Panel(std::string& out, double x, double y, double width, double height);
  Panel& x_range(double lo, double hi, bool log = false);
  Panel& y_range(double lo, double hi, bool log = false);
  [[nodiscard]] double X(double v) const { return x_(v); }
  [[nodiscard]] double Y(double v) const { return y_(v); }
  [[nodiscard]] double left() const { return x0_; }
  [[nodiscard]] double top() const { return y0_; }
  [[nodiscard]] double width() const { return w_; }
  [[nodiscard]] double height() const { return h_; }

  /// Frame, grid and tick labels, the title above and the axis labels; `x_ticks` and
  /// `y_ticks` are how many ticks to aim for (0: none on that axis).
  void frame(std::string_view title, std::string_view x_label, std::string_view y_label,
             int x_ticks = 8, int y_ticks = 6);
  /// Polyline through (x, y) in data coordinates, broken at non-finite values, clamped to the
  /// panel; `tooltip` becomes the element's <title>.
  void line(const std::vector<double>& x, const std::vector<double>& y, std::string_view color,
            double stroke_width = 1.0, std::string_view tooltip = {}, bool dashed = false);
  /// A circle per point; `tips` (empty or one per point) become <title>s.
  void points(const std::vector<double>& x, const std::vector<double>& y, std::string_view color,
              double radius = 3.0, const std::vector<std::string>& tips = {});
  /// Many small dots as one path element (round caps of zero-length segments): far smaller
  /// and quicker to draw than a circle per point.
  void dots(const std::vector<double>& x, const std::vector<double>& y, std::string_view color,
            double size = 2.5, double opacity = 1.0);
  /// A vertical band from data x0 to x1 over the whole height, with `text` at its top.
  void band(double x0, double x1, std::string_view fill, double opacity, std::string_view text,
            std::string_view tooltip = {});
  /// A filled rectangle between data corners (x0, y0) and (x1, y1).
  void box(double x0, double y0, double x1, double y1, std::string_view fill,
           std::string_view tooltip = {}, double opacity = 1.0);
  /// A horizontal reference line at data y (not data: a guide).
  void guide_y(double y, std::string_view color = "#555", bool dashed = true);
  /// Vertical error bar from y_lo to y_hi at x.
  void error_bar(double x, double y_lo, double y_hi, std::string_view color);
  /// Text at data coordinates.
  void text(double x, double y, std::string_view text, int size = 11,
            std::string_view anchor = "middle", std::string_view color = "#222");
  /// Where a legend goes.
  enum class Place { kInsideLeft, kInsideRight, kOutsideRight, kBelow };
  /// Legend, one line per entry (kBelow: one row under the x label, 46 px below the panel).
  void legend(const std::vector<LegendEntry>& entries, Place place = Place::kInsideLeft);

 private:
  [[nodiscard]] double cx(double v) const;
  [[nodiscard]] double cy(double v) const;
  std::string& out_;
  double x0_, y0_, w_, h_;
  Scale x_, y_;
};

}  // namespace plumb::svg
