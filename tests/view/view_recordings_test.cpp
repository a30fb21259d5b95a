// `plumb view` on every public recording of ../shared/data that `plumb calibrate` accepts:
// the page's pose count and covered cells at the log's end are inspect's, its still
// intervals found by the library call inspect makes (detect::detect_poses, the same
// options) and their cells those of a PoseProgress fed them; inspect's own printed count
// agrees; the calibration is there; the magnetometer's readings are all counted and their
// ellipsoid fitted. Skipped when the folder is absent (failed under CI=true).
//
// The others do not calibrate (plumb calibrate on each, in its words): the sunsided and
// tedaldi "unmoved" and static logs (1-2 poses, a magnetometer that was not turned), the
// ULog samples (1-5 poses: flights), the imucal Ferraris sessions (6 poses; 9 in 6
// orientations), the bags (no IMU topic, flights or a still INS, too few magnetometer
// readings), and the reference-parameter CSVs (not logs). xsens_gyro.mat alone is read as
// four accelerometer columns; it is the gyroscope of the imu_tk pair tested here.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <iostream>
#include <regex>

#include "plumb/capture/pose_progress.hpp"
#include "plumb/detect/poses.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "support/test_support.hpp"
#include "view/view_support.hpp"

namespace plumb {
namespace {

struct Recording {
  std::vector<std::string> files;  // relative to ../shared/data; two: --accel, --gyro
  double rate_hz = 0;              // --rate
};

const std::vector<Recording> kRecordings = {
    {{"imu_tk/xsens_acc.mat", "imu_tk/xsens_gyro.mat"}},
    {{"mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv"}},
    {{"mpu6050_hmc5883l_sunsided/full-sphere_hmc5883l.csv"}},
    {{"mpu6050_tedaldi_tomisuarez/example_data_calibration.csv"}},
    {{"ck_explorer_acc_mag/acc_log.csv"}, 50},
    {{"ck_explorer_acc_mag/acc_mag_log.csv"}, 50},
    {{"qmc5883l_mag_tomisuarez/filtered_raw_data.csv"}},
    {{"qmc5883l_mag_tomisuarez/noisy_raw_data.csv"}},
};

std::string log_args(const std::vector<std::string>& paths, double rate_hz) {
  std::string s =
      paths.size() == 2 ? fmt::format("--accel {} --gyro {}", paths[0], paths[1]) : paths[0];
  if (rate_hz > 0) s += fmt::format(" --rate {:g}", rate_hz);
  return s;
}

io::ImuLog read(const std::vector<std::string>& paths, double rate_hz) {
  io::ReadOptions ro;
  if (rate_hz > 0) ro.rate_hz = rate_hz;
  if (paths.size() == 2) {
    io::SplitPaths split;
    split.accel = paths[0];
    split.gyro = paths[1];
    return io::read_split_logs(split, ro);
  }
  return io::read_log(paths[0], ro);
}

TEST(ViewRecordings, PageShowsInspectsPosesAndCoverageOnEveryRecordingThatCalibrates) {
  PLUMB_REQUIRE_DATA(root, "imu_tk/xsens_acc.mat");
  test::TempDir dir;
  for (const auto& r : kRecordings) {
    SCOPED_TRACE(r.files[0]);
    std::vector<std::string> paths;
    for (const auto& f : r.files) {
      paths.push_back(test::shared_data(f));
      ASSERT_FALSE(paths.back().empty()) << f << " not found";
    }
    const std::string args = log_args(paths, r.rate_hz);
    ASSERT_EQ(test::run_cli("calibrate -q " + args + " -o " + dir.path("c.yaml")).exit_code, 0);

    std::vector<std::string> argv = {"view"};
    std::istringstream words(args);
    for (std::string w; words >> w;) argv.push_back(w);
    test::Background v(dir, argv);
    const int port = v.wait_for_port(120);
    ASSERT_GT(port, 0) << v.err();
    const std::string end = test::http_get(port, "/state").body;
    EXPECT_EQ(v.stop(SIGTERM), 0) << v.err();
    const std::size_t page_poses = std::stoul(test::json_field(end, "coverage.poses"));
    const int page_cells = std::stoi(test::json_field(end, "coverage.cells_covered"));

    // inspect's poses: the library call it makes, and the count it prints.
    const io::ImuLog log = read(paths, r.rate_hz);
    std::size_t poses = 0;
    int cells = 0;
    if (log.has_accel()) {
      const detect::PoseDetection found = detect::detect_poses(log, {});
      capture::PoseProgress progress;
      for (const auto& p : found.poses) progress.add(p);
      poses = found.poses.size();
      cells = progress.cells_covered();
    }
    EXPECT_EQ(page_poses, poses);
    EXPECT_EQ(page_cells, cells);
    const auto inspect = test::run_cli("inspect " + args);
    ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
    std::smatch m;
    if (std::regex_search(inspect.out, m, std::regex(R"(still intervals at [^:]*: (\d+))")))
      EXPECT_EQ(std::stoul(m[1].str()), page_poses);
    else
      EXPECT_EQ(page_poses, 0u) << inspect.out;  // no accelerometer: inspect finds none

    EXPECT_EQ(test::json_field(end, "calibration_error"), "");
    EXPECT_NE(test::json_field(end, "calibration"), "~");
    EXPECT_EQ(std::stoul(test::json_field(end, "mag.samples")), log.mag_raw.size());
    if (log.has_mag()) {
      EXPECT_NE(test::json_field(end, "mag.ellipsoid"), "~");
    }
    std::cout << fmt::format("{}: page {} poses, {} of 26 cells (inspect's: {}, {})\n", r.files[0],
                             page_poses, page_cells, poses, cells);
  }
}

}  // namespace
}  // namespace plumb
