// --report on plumb calibrate and plumb noise: the file written with what the run found, and
// a path that cannot be written refused up front in one line, leaving nothing behind.

#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

TEST(ReportCli, CalibrateWritesTheReportWithTheCommandAndPoses) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), html = dir.path("report.html");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --poses 18 --seed 2").exit_code, 0);
  const auto r = run_cli("calibrate " + rec + " --poses --report " + html);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote " + html + " (report)"), std::string::npos) << r.err;
  const std::string page = test::slurp(html);
  EXPECT_NE(page.find(std::string(PLUMB_CLI) + " calibrate " + rec + " --poses --report " + html),
            std::string::npos)
      << "the exact command";
  // The pose count the summary prints is the number of markers per series.
  const auto p = r.out.find("poses:       ");
  ASSERT_NE(p, std::string::npos);
  const int poses = std::stoi(r.out.substr(p + 13));
  const auto plot = page.substr(page.find("data-plot=\"pose-residuals\""));
  EXPECT_EQ(test::count_of(plot.substr(0, plot.find("</svg>")), "<circle class=\"data\""),
            2u * static_cast<unsigned>(poses));
  EXPECT_NE(page.find("data-plot=\"motions\""), std::string::npos);
}

TEST(ReportCli, UnwritableReportFailsInOneLineBeforeAnyWork) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), yaml = dir.path("calib.yaml");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --poses 12 --seed 3").exit_code, 0);
  const std::string bad = dir.path("missing-dir/report.html");
  const auto r = run_cli("calibrate -q " + rec + " -o " + yaml + " --report " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(test::count_of(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find("plumb: " + bad + ": cannot write"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "nothing computed: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(yaml));
  EXPECT_FALSE(std::filesystem::exists(bad));
  // The report never overwrites the log.
  const auto same = run_cli("calibrate -q " + rec + " --report " + rec);
  EXPECT_EQ(same.exit_code, 2);
  EXPECT_NE(same.err.find("refusing to write over an input file"), std::string::npos) << same.err;
}

TEST(ReportCli, FailedCalibrationLeavesNoReport) {
  TempDir dir;
  // Too few poses to fit: the run fails after the report was opened.
  const std::string rec = dir.path("rec.csv"), html = dir.path("report.html");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --poses 4 --seed 3").exit_code, 0);
  const auto r = run_cli("calibrate -q " + rec + " --report " + html);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(html));
  for (const auto& e : std::filesystem::directory_iterator(dir.path("")))
    EXPECT_EQ(e.path().filename().string().find(".report.html"), std::string::npos)
        << "temporary file left: " << e.path();
}

TEST(ReportCli, NoiseWritesAllanCurvesAndFigures) {
  TempDir dir;
  const std::string rec = dir.path("still.csv"), html = dir.path("noise.html");
  ASSERT_EQ(run_cli("simulate-still -q -o " + rec + " --hours 0.05 --rate 100").exit_code, 0);
  const auto r = run_cli("noise -q " + rec + " --report " + html);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = test::slurp(html);
  EXPECT_NE(page.find("data-plot=\"allan\""), std::string::npos);
  EXPECT_NE(page.find("data-plot=\"log\""), std::string::npos);
  EXPECT_EQ(test::count_of(page, "N white noise density"), 6u) << "a table per axis";
  EXPECT_GE(test::count_of(page, "class=\"data read-off\""), 12u);
  const auto bad = run_cli("noise -q " + rec + " --report " + dir.path("nope/x.html"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(test::count_of(bad.err, "\n"), 1u) << bad.err;
}

}  // namespace
}  // namespace plumb
