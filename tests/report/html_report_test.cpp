// The HTML report as text: every section present with the right amount of data, nothing to
// fetch, bounded size, atomic writes.

#include "plumb/report/html_report.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "report/simulated_report.hpp"
#include "support/test_support.hpp"

namespace plumb::report {
namespace {

// The markup of the <svg> whose data-plot is `name` (empty when absent).
std::string plot(const std::string& html, const std::string& name) {
  const auto b = html.find("data-plot=\"" + name + "\"");
  if (b == std::string::npos) return {};
  return html.substr(b, html.find("</svg>", b) - b);
}

TEST(HtmlReport, CalibrationReportDrawsEverySectionFromTheResults) {
  const auto sim = test::simulated_report();
  const std::string html = render_html(sim.data);
  const std::size_t poses = sim.accel.poses.size();
  ASSERT_GE(poses, 15u);

  // The log: 3 traces per sensor, one band per still interval on each of the two plots.
  const std::string log = plot(html, "log");
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(test::count_of(log, "<polyline class=\"data\""), 6u);
  EXPECT_EQ(test::count_of(log, "<rect class=\"data\""), 2 * sim.still_parts);
  EXPECT_NE(log.find(">1</text>"), std::string::npos) << "pose numbers";
  // Per pose before and after, with a tooltip naming the numbers.
  const std::string pr = plot(html, "pose-residuals");
  EXPECT_EQ(test::count_of(pr, "<circle class=\"data\""), 2 * poses);
  EXPECT_NE(pr.find(fmt::format("pose 1: before {:.6g}", sim.accel.fit.residual_before[0])),
            std::string::npos);
  EXPECT_GE(test::count_of(pr, "<rect class=\"data\""), 1u) << "histogram";
  // Every pose on the sphere; the simulator spreads them, so few directions are missing.
  const std::string cov = plot(html, "coverage");
  EXPECT_EQ(test::count_of(cov, "<circle class=\"data\""), poses);
  EXPECT_EQ(test::count_of(cov, "<rect class=\"data\""), sim.data.coverage->missing.size());
  EXPECT_LT(sim.data.coverage->missing.size(), sim.data.coverage->grid_directions / 4);
  // Two markers per motion.
  EXPECT_EQ(test::count_of(plot(html, "motions"), "<circle class=\"data\""),
            2 * sim.gyro.motions.size());
  // Magnetometer: before and after in three projections, the norm over time.
  const std::string mag = plot(html, "magnetometer");
  EXPECT_EQ(test::count_of(mag, "<path class=\"data\""), 6u);
  EXPECT_EQ(test::count_of(mag, "<polyline class=\"data\""), 2u);
  // The after samples lie on the unit sphere, the before ones do not.
  for (const auto& v : sim.data.mag->after) ASSERT_NEAR(v.norm(), 1.0, 0.05);
  double spread = 0;
  for (const auto& v : sim.data.mag->before) spread = std::max(spread, std::abs(v.norm() - 1));
  EXPECT_GT(spread, 0.2);

  // Parameters with their 1-sigma, the command and the version.
  EXPECT_NE(html.find(fmt::format("{:.6g}", sim.accel.fit.model.bias.x())), std::string::npos);
  EXPECT_NE(html.find(fmt::format("± {:.2g}", sim.accel.fit.sigma[0])), std::string::npos);
  // The magnetometer's table has its sigma column too: offset and every matrix entry.
  ASSERT_GT(sim.mag.offset_sigma.minCoeff(), 0);
  EXPECT_NE(
      html.find(fmt::format("<td>h_x</td><td class=\"num\">{:.6g}</td><td class=\"num\">± {:.2g}",
                            sim.mag.model.offset.x(), sim.mag.offset_sigma.x())),
      std::string::npos);
  EXPECT_NE(
      html.find(fmt::format("<td>A_yz</td><td class=\"num\">{:.6g}</td><td class=\"num\">± {:.2g}",
                            sim.mag.model.matrix(1, 2), sim.mag.model_matrix_sigma(1, 2))),
      std::string::npos);
  EXPECT_NE(html.find("plumb calibrate simulated.csv --report r.html"), std::string::npos);
  EXPECT_NE(html.find(std::string("plumb ") + PLUMB_VERSION), std::string::npos);
}

TEST(HtmlReport, IsSelfContained) {
  const std::string html = render_html(test::simulated_report().data);
  for (const char* bad :
       {"http:", "https:", "<script", "<link", "src=", "url(", "@import", "@font-face", "href"})
    EXPECT_EQ(html.find(bad), std::string::npos) << bad;
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<meta charset=\"utf-8\">"), std::string::npos);
}

TEST(HtmlReport, WarningsAreEscapedAndShown) {
  ReportData d;
  d.title = "t";
  d.warnings.push_back("pose 3 <moved> & more");
  const std::string html = render_html(d);
  EXPECT_NE(html.find("<div class=\"warn\">pose 3 &lt;moved&gt; &amp; more</div>"),
            std::string::npos);
  d.warnings.clear();
  EXPECT_NE(render_html(d).find("<p class=\"ok\">none</p>"), std::string::npos);
}

TEST(HtmlReport, UncoveredDirectionsAreThoseFarFromEveryPose) {
  // Poses only around +z: the lower hemisphere is missing, the top is not.
  const std::vector<Eigen::Vector3d> up = {{0, 0, 1}, {0.5, 0, 0.866}, {-0.5, 0, 0.866}};
  const auto grid = icosphere(2);
  const auto missing = uncovered_directions(up, grid, 40);
  bool bottom = false;
  for (const auto& g : missing) {
    EXPECT_LT(g.z(), std::cos(40.0 / 57.29577951308232) + 1e-9);
    if (g.z() < -0.99) bottom = true;
  }
  EXPECT_TRUE(bottom);
  EXPECT_GT(missing.size(), grid.size() / 2);
  EXPECT_TRUE(uncovered_directions(grid, grid, 1).empty());
}

TEST(HtmlReport, WriteFailsWholeAndLeavesNoFile) {
  test::TempDir dir;
  const std::string bad = dir.path("no-such-dir/report.html");
  try {
    write_html_report(bad, ReportData{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(bad));
  const std::string good = dir.path("r.html");
  write_html_report(good, ReportData{});
  EXPECT_EQ(test::slurp(good), render_html(ReportData{}));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path("")),
                          std::filesystem::directory_iterator{}),
            1)
      << "no temporary file left behind";
}

}  // namespace
}  // namespace plumb::report
