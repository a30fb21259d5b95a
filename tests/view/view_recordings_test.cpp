// `plumb view` on the public recordings of ../shared/data that calibrate and have an
// accelerometer (the magnetometer-only logs have no poses to show): the page's pose count and
// covered cells at the log's end equal the live session's replay of the same log through the
// library, and its calibration is calibrate's. What is compared is the live session's count,
// not inspect's: inspect counts the batch detector's still intervals (thresholds chosen over
// the whole log, the still start's rule), the page what `plumb record` would have counted
// sample by sample; both are printed. Skipped when the folder is absent.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <iostream>
#include <regex>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/view/replay.hpp"
#include "support/test_support.hpp"
#include "view/view_support.hpp"

namespace plumb {
namespace {

struct Recording {
  std::vector<std::string> files;  // relative to ../shared/data; two: --accel, --gyro
  std::string flags;
  double rate_hz = 0;  // --rate
};

const std::vector<Recording> kRecordings = {
    {{"imu_tk/xsens_acc.mat", "imu_tk/xsens_gyro.mat"}, ""},
    {{"mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv"}, ""},
    {{"mpu6050_tedaldi_tomisuarez/example_data_calibration.csv"}, ""},
    {{"ck_explorer_acc_mag/acc_log.csv"}, "--rate 50", 50},
    {{"ck_explorer_acc_mag/acc_mag_log.csv"}, "--rate 50", 50},
};

TEST(ViewRecordings, PageIsTheLiveReplayOfEveryRecordingThatCalibrates) {
  PLUMB_REQUIRE_DATA(root, "imu_tk/xsens_acc.mat");
  test::TempDir dir;
  for (const auto& r : kRecordings) {
    SCOPED_TRACE(r.files[0]);
    std::vector<std::string> paths;
    for (const auto& f : r.files) {
      paths.push_back(test::shared_data(f));
      ASSERT_FALSE(paths.back().empty()) << f << " not found";
    }
    std::vector<std::string> args = {"view"};
    if (paths.size() == 2) {
      args.insert(args.end(), {"--accel", paths[0], "--gyro", paths[1]});
    } else {
      args.push_back(paths[0]);
    }
    if (r.rate_hz > 0) args.insert(args.end(), {"--rate", fmt::format("{:g}", r.rate_hz)});
    test::Background v(dir, args);
    const int port = v.wait_for_port(120);
    ASSERT_GT(port, 0) << v.err();
    const std::string end = test::http_get(port, "/state").body;
    EXPECT_EQ(v.stop(SIGTERM), 0) << v.err();

    io::ReadOptions ro;
    if (r.rate_hz > 0) ro.rate_hz = r.rate_hz;
    io::SplitPaths split;
    if (paths.size() == 2) {
      split.accel = paths[0];
      split.gyro = paths[1];
    }
    const io::ImuLog log =
        paths.size() == 2 ? io::read_split_logs(split, ro) : io::read_log(paths[0], ro);
    const auto replay = view::replay(log, {}, view::replay_step(log.duration_s()), log.source);
    const auto& last = replay.states.back();
    EXPECT_EQ(std::stoul(test::json_field(end, "coverage.poses")), last.poses);
    EXPECT_EQ(std::stoi(test::json_field(end, "coverage.cells_covered")), last.cells_covered);
    EXPECT_EQ(test::json_field(end, "calibration_error"), "");
    // The magnetometer's readings, all counted (ck_explorer's acc_mag_log has them).
    EXPECT_EQ(std::stoul(test::json_field(end, "mag.samples")), log.mag_raw.size());
    EXPECT_NE(test::json_field(end, "calibration.accelerometer"), "~");

    const std::string log_args =
        (paths.size() == 2 ? fmt::format("--accel {} --gyro {}", paths[0], paths[1]) : paths[0]) +
        " " + r.flags;
    const auto inspect = test::run_cli("inspect " + log_args);
    ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
    std::smatch m;
    const bool found =
        std::regex_search(inspect.out, m, std::regex(R"(still intervals at [^:]*: (\d+))"));
    std::cout << fmt::format("{}: page {} poses, {} cells; inspect {} still intervals\n",
                             r.files[0], last.poses, last.cells_covered, found ? m[1].str() : "?");
  }
}

}  // namespace
}  // namespace plumb
