// The public recordings that calibrate (../shared/data), added to one calibration store
// through the command line: each recording its own device, and the recordings of one sensor
// as one device's sessions (ck_explorer's two logs of one board; the QMC5883L's raw log and
// the same recording filtered). `history --all` prints the spread of each parameter over
// the units and every device's sessions. Skipped when the folder is absent.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "plumb/history/store.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

struct Recording {
  std::string device;
  std::vector<std::string> files;  // relative to ../shared/data; two: --accel, --gyro
  std::string flags;
};

// Every recording of ../shared/data that `plumb calibrate` calibrates; the others (too few
// poses, no IMU topic, no still interval) are refused, each with its reason
// (RealRecordings.*, SharedBags.*).
const std::vector<Recording> kRecordings = {
    {"xsens", {"imu_tk/xsens_acc.mat", "imu_tk/xsens_gyro.mat"}, ""},
    {"mpu6050_sunsided", {"mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv"}, ""},
    {"hmc5883l_sunsided", {"mpu6050_hmc5883l_sunsided/full-sphere_hmc5883l.csv"}, ""},
    {"mpu6050_tedaldi", {"mpu6050_tedaldi_tomisuarez/example_data_calibration.csv"}, ""},
    {"qmc5883l", {"qmc5883l_mag_tomisuarez/noisy_raw_data.csv"}, ""},
    {"qmc5883l", {"qmc5883l_mag_tomisuarez/filtered_raw_data.csv"}, ""},
    {"ck_explorer", {"ck_explorer_acc_mag/acc_log.csv"}, "--rate 50"},
    {"ck_explorer", {"ck_explorer_acc_mag/acc_mag_log.csv"}, "--rate 50"},
};

TEST(HistoryRecordings, EveryRecordingThatCalibratesInOneStore) {
  PLUMB_REQUIRE_DATA(root, "imu_tk/xsens_acc.mat");
  test::TempDir dir;
  const std::string db = dir.path("cal.db");
  for (const auto& r : kRecordings) {
    std::vector<std::string> paths;
    for (const auto& f : r.files) {
      paths.push_back(test::shared_data(f));
      ASSERT_FALSE(paths.back().empty()) << f << " not found";
    }
    const std::string log =
        paths.size() == 2 ? fmt::format("--accel {} --gyro {}", paths[0], paths[1]) : paths[0];
    const auto c = test::run_cli(
        fmt::format("calibrate -q {} {} --store {} --device {}", log, r.flags, db, r.device));
    ASSERT_EQ(c.exit_code, 0) << r.files[0] << ": " << c.err;
  }
  const history::Store store(db, history::Store::Access::kRead);
  EXPECT_EQ(store.sessions().size(), kRecordings.size());
  EXPECT_EQ(store.devices().size(), 6u);
  EXPECT_EQ(store.sessions("ck_explorer").size(), 2u);
  EXPECT_EQ(
      store.sessions("xsens").at(0).recording.log_name,
      test::shared_data("imu_tk/xsens_acc.mat") + "," + test::shared_data("imu_tk/xsens_gyro.mat"));
  const auto h = test::run_cli("history --all " + db);
  ASSERT_EQ(h.exit_code, 0) << h.err;
  std::cout << h.out;  // the figures, for the reader of the test log
  EXPECT_NE(h.out.find("spread over 6 devices"), std::string::npos) << h.out;
  for (const char* d :
       {"xsens: 1 session", "mpu6050_sunsided: 1 session", "hmc5883l_sunsided: 1 session",
        "mpu6050_tedaldi: 1 session", "qmc5883l: 2 sessions", "ck_explorer: 2 sessions"})
    EXPECT_NE(h.out.find(std::string("device ") + d), std::string::npos) << d;
  // Both two-session devices have a repeatability table, the others none.
  EXPECT_EQ(test::count_of(h.out, "repeatability: chi-square"), 2u) << h.out;
}

}  // namespace
}  // namespace plumb
