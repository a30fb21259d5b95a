// plumb track from the command line: the per-sample CSV, the updated calibration (with the
// temperature line), the report, standard input, and refusals without half-written output.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;

class TrackCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    ASSERT_EQ(run_cli("simulate -q --shuffle --gyro-temp 0.02 --seed 4 -o " + rec() + " --truth " +
                      truth())
                  .exit_code,
              0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string rec() { return dir_->path("rec.csv"); }
  static std::string truth() { return dir_->path("truth.yaml"); }
  static test::TempDir* dir_;
};
test::TempDir* TrackCli::dir_ = nullptr;

TEST_F(TrackCli, WritesTheStatesAndTheUpdatedCalibration) {
  const std::string out = dir_->path("track.csv"), upd = dir_->path("new.yaml");
  const std::string html = dir_->path("track.html");
  auto r = run_cli("track " + rec() + " -c " + truth() + " -o " + out + " --every 10 " +
                   "--update-calibration " + upd + " --report " + html + " --gyro-walk 2e-4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("observed: gyro xyz"), std::string::npos) << r.out;
  const std::string csv = test::slurp(out);
  EXPECT_EQ(csv.substr(0, 18), "t_s,qw,qx,qy,qz,bg");
  // 16800 samples every 10th, and the header.
  EXPECT_EQ(test::count_of(csv, "\n"), 1681u);
  // The truth calibration is handed in: what is left is small and the line stays the truth's.
  const auto t = io::read_calibration(truth());
  const auto u = io::read_calibration(upd);
  const Eigen::Vector3d d = u.gyroscope->model.bias_temp - t.gyroscope->model.bias_temp;
  // [counts/K]; the truth's slopes are ~2.6 counts/K (0.02 deg/s/K at 131 LSB per deg/s).
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 0.5) << d.transpose();
  EXPECT_TRUE(u.gyroscope->sigma.has_value());
  EXPECT_NE(test::slurp(html).find("gyroscope bias x"), std::string::npos);
}

TEST_F(TrackCli, ReadsStandardInput) {
  const std::string out = dir_->path("stdin.csv");
  // run_cli gives the command /dev/null for input: run it with the log on standard input.
  const int status = std::system((std::string(PLUMB_CLI) + " track --stdin -q -c " + truth() +
                                  " -o " + out + " --every 100 < " + rec())
                                     .c_str());
  ASSERT_EQ(status, 0);
  EXPECT_EQ(test::count_of(test::slurp(out), "\n"), 169u);
}

TEST_F(TrackCli, RefusesBadInputWithoutOutput) {
  const std::string bad = dir_->path("bad.csv"), out = dir_->path("bad_track.csv");
  {
    std::string text = test::slurp(rec());
    text.insert(text.find('\n', 2000) + 1, "1.0,1,2,oops,4,5,6,30\n");
    dir_->write("bad.csv", text);
  }
  auto r = run_cli("track " + bad + " -c " + truth() + " -o " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.csv:"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  auto no_cal = run_cli("track " + rec() + " -c " + dir_->path("missing.yaml"));
  EXPECT_EQ(no_cal.exit_code, 2);
}

}  // namespace
}  // namespace plumb
