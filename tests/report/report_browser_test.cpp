// The report in a real browser: headless Chromium (Debian's `chromium`) with a fresh profile
// and the network pointed at a closed port renders the report; a small script appended to a
// copy counts, per plot, the data elements that have a non-empty box on the page, and how
// many resources the page fetched; --dump-dom brings the counts back. A screenshot is then
// decoded by Chromium itself (a canvas over the PNG as a data: URL) to count its colours.
// Skipped, saying so, when chromium is not installed.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "plumb/report/html_report.hpp"
#include "report/simulated_report.hpp"
#include "support/chromium.hpp"
#include "support/test_support.hpp"

namespace plumb::report {
namespace {

// Chromium headless on the report file `file`, nothing but the file reachable.
std::string chromium(const std::string& exe, const test::TempDir& dir, const std::string& flags,
                     const std::string& file) {
  return test::run_chromium(exe, dir, flags, "file://" + file, test::PageNetwork::kNone);
}

// Appended to a copy of the report: one line per plot, "name polylines circles rects paths
// readoffs", counting data elements that drew something (a box larger than nothing), then the
// number of resources the page loaded.
constexpr const char* kCheckScript = R"(<pre id="plumb-check"></pre>
<script>
(function () {
  var lines = [];
  document.querySelectorAll('svg.plot').forEach(function (svg) {
    var n = { polyline: 0, circle: 0, rect: 0, path: 0, readoff: 0 };
    svg.querySelectorAll('.data').forEach(function (e) {
      var b = e.getBBox();
      var drew = b.width > 0 || b.height > 0 || (e.tagName === 'circle' && e.r.baseVal.value > 0);
      if (e.tagName === 'polyline' && e.points.numberOfItems < 2) drew = false;
      if (drew) n[e.tagName] += 1;
      if (drew && e.classList.contains('read-off')) n.readoff += 1;
    });
    var r = svg.getBoundingClientRect();
    lines.push('plot ' + svg.getAttribute('data-plot') + ' ' + n.polyline + ' ' + n.circle + ' ' +
               n.rect + ' ' + n.path + ' ' + n.readoff + ' ' + Math.round(r.width) + ' ' +
               Math.round(r.height));
  });
  lines.push('resources ' + performance.getEntriesByType('resource').length);
  document.getElementById('plumb-check').textContent = lines.join('\n');
})();
</script>
)";

struct PlotCounts {
  int polylines = 0, circles = 0, rects = 0, paths = 0, read_offs = 0, width = 0, height = 0;
};

std::map<std::string, PlotCounts> check_in_browser(const std::string& exe, const test::TempDir& dir,
                                                   const std::string& html, int& resources) {
  std::string page = html;
  page.insert(page.rfind("</body>"), kCheckScript);
  const std::string path = dir.write("checked.html", page);
  const std::string dom = chromium(exe, dir, "--dump-dom", path);
  const auto b = dom.find("<pre id=\"plumb-check\">");
  EXPECT_NE(b, std::string::npos) << dom.substr(0, 500);
  std::map<std::string, PlotCounts> plots;
  resources = -1;
  if (b == std::string::npos) return plots;
  std::stringstream ss(dom.substr(b + 22, dom.find("</pre>", b) - b - 22));
  std::string word;
  while (ss >> word) {
    if (word == "resources") {
      ss >> resources;
    } else if (word == "plot") {
      std::string name;
      PlotCounts c;
      ss >> name >> c.polylines >> c.circles >> c.rects >> c.paths >> c.read_offs >> c.width >>
          c.height;
      plots[name] = c;
    }
  }
  return plots;
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v =
        (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

struct PixelStats {
  int width = 0, height = 0, colours = 0;
  double non_white = 0;  // fraction of pixels that are not near white
};

// Screenshot of `html_path` at width × height, decoded by Chromium: size, distinct colours
// (4 bits a channel) and the fraction of non-white pixels.
PixelStats screenshot_stats(const std::string& exe, const test::TempDir& dir,
                            const std::string& html_path, int width, int height,
                            const std::string& png) {
  chromium(exe, dir, fmt::format("--screenshot='{}' --window-size={},{}", png, width, height),
           html_path);
  const std::string bytes = test::slurp(png);
  EXPECT_EQ(bytes.substr(1, 3), "PNG") << "no PNG from chromium";
  const std::string page =
      "<!DOCTYPE html><html><body><img id=\"shot\" src=\"data:image/png;base64," + base64(bytes) +
      "\"><pre id=\"stats\"></pre><script>\n"
      "window.addEventListener('load', function () {\n"
      "  var img = document.getElementById('shot');\n"
      "  var c = document.createElement('canvas'); c.width = img.naturalWidth;\n"
      "  c.height = img.naturalHeight; var g = c.getContext('2d'); g.drawImage(img, 0, 0);\n"
      "  var d = g.getImageData(0, 0, c.width, c.height).data; var seen = {}, colours = 0, dark = "
      "0;\n"
      "  for (var i = 0; i < d.length; i += 4) {\n"
      "    var key = (d[i] >> 4) * 256 + (d[i + 1] >> 4) * 16 + (d[i + 2] >> 4);\n"
      "    if (!seen[key]) { seen[key] = 1; colours++; }\n"
      "    if (d[i] + d[i + 1] + d[i + 2] < 720) dark++;\n"
      "  }\n"
      "  document.getElementById('stats').textContent = c.width + ' ' + c.height + ' ' + colours +"
      " ' ' + (dark / (d.length / 4));\n"
      "});\n</script></body></html>";
  const std::string path = dir.write("pixels.html", page);
  const std::string dom = chromium(exe, dir, "--dump-dom --virtual-time-budget=10000", path);
  PixelStats s;
  const auto b = dom.find("<pre id=\"stats\">");
  EXPECT_NE(b, std::string::npos);
  if (b != std::string::npos)
    std::stringstream(dom.substr(b + 16)) >> s.width >> s.height >> s.colours >> s.non_white;
  return s;
}

#define PLUMB_REQUIRE_CHROMIUM(var)                                         \
  const std::string var = test::find_chromium();                            \
  if (var.empty())                                                          \
  PLUMB_SKIP_UNLESS_CI(                                                     \
      "skipped: chromium is not installed (apt-get install chromium); the " \
      "report is not checked in a browser")

TEST(ReportInBrowser, CalibrationReportDrawsEveryPlotWithData) {
  PLUMB_REQUIRE_CHROMIUM(exe);
  test::TempDir dir;
  const auto sim = test::simulated_report();
  const std::string html = render_html(sim.data);
  int resources = -1;
  const auto plots = check_in_browser(exe, dir, html, resources);
  EXPECT_EQ(resources, 0) << "the report fetched something";
  const int poses = static_cast<int>(sim.accel.poses.size());
  const int motions = static_cast<int>(sim.gyro.motions.size());
  ASSERT_EQ(plots.size(), 5u);
  const auto& log = plots.at("log");
  EXPECT_EQ(log.polylines, 6);
  EXPECT_EQ(log.rects, 2 * static_cast<int>(sim.still_parts));
  EXPECT_EQ(plots.at("pose-residuals").circles, 2 * poses);
  EXPECT_GE(plots.at("pose-residuals").rects, 1);
  EXPECT_EQ(plots.at("coverage").circles, poses);
  EXPECT_EQ(plots.at("motions").circles, 2 * motions);
  EXPECT_EQ(plots.at("motions").polylines, 2);
  EXPECT_EQ(plots.at("magnetometer").paths, 6);
  EXPECT_EQ(plots.at("magnetometer").polylines, 2);
  for (const auto& [name, c] : plots) {
    EXPECT_GT(c.width, 400) << name << " laid out too narrow";
    EXPECT_GT(c.height, 150) << name;
  }

  const std::string report = dir.write("report.html", html);
  const auto px = screenshot_stats(exe, dir, report, 1100, 3000, dir.path("shot.png"));
  EXPECT_EQ(px.width, 1100);
  EXPECT_EQ(px.height, 3000);
  EXPECT_GT(px.colours, 40) << "screenshot looks blank";
  EXPECT_GT(px.non_white, 0.03) << "screenshot looks blank";
  // A blank page of the same size, to show the measure tells them apart.
  const auto blank = screenshot_stats(exe, dir, dir.write("blank.html", "<html></html>"), 1100,
                                      3000, dir.path("blank.png"));
  EXPECT_LT(blank.colours, 3);
  EXPECT_LT(blank.non_white, 0.001);
}

TEST(ReportInBrowser, NoiseReportDrawsAllanCurvesAndTheRecording) {
  PLUMB_REQUIRE_CHROMIUM(exe);
  test::TempDir dir;
  const std::string rec = dir.path("still.csv"), out = dir.path("noise.html");
  auto sim = test::run_cli("simulate-still -q -o " + rec + " --hours 0.1 --rate 100 --seed 4");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto r = test::run_cli("noise -q " + rec + " --report " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int resources = -1;
  const auto plots = check_in_browser(exe, dir, test::slurp(out), resources);
  EXPECT_EQ(resources, 0);
  ASSERT_EQ(plots.size(), 2u);
  EXPECT_EQ(plots.at("log").polylines, 6);
  const auto& allan = plots.at("allan");
  EXPECT_EQ(allan.polylines, 6) << "one fitted model per axis";
  EXPECT_GT(allan.circles, 6 * 20) << "the measured points";
  EXPECT_GE(allan.read_offs, 6 * 2) << "N and B read-offs on every axis";
  const auto px = screenshot_stats(exe, dir, out, 1100, 1600, dir.path("noise.png"));
  EXPECT_GT(px.colours, 40);
  EXPECT_GT(px.non_white, 0.03);
}

}  // namespace
}  // namespace plumb::report
