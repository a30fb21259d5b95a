// plumb export -f px4 | ardupilot and plumb noise --px4 | --ardupilot on the command line:
// the files written, the notes, one-line refusals with exit 2 and nothing written.

#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::count_of;
using test::run_cli;
using test::slurp;
using test::TempDir;

class AutopilotCli : public ::testing::Test {
 protected:
  TempDir dir;
  std::string calibration(const std::string& log_block) const {
    return dir.write("cal.yaml",
                     "format: plumb-calibration/1\n"
                     "accelerometer:\n"
                     "  input_units: m/s^2\n"
                     "  output_units: m/s^2\n"
                     "  bias: [0.12, -0.31, 0.25]\n"
                     "  scale: [1.004, 0.997, 1.011]\n"
                     "  nonorthogonality: [0.004, -0.006, 0.002]\n"
                     "gyroscope:\n"
                     "  input_units: rad/s\n"
                     "  output_units: rad/s\n"
                     "  bias: [0.011, -0.004, 0.007]\n"
                     "  matrix: [[1.006, 0.003, -0.002], [-0.004, 0.995, 0.005], "
                     "[0.001, -0.003, 1.01]]\n" +
                         log_block);
  }
};

TEST_F(AutopilotCli, Px4FileHasTheBlockTheDeviceIdAndTheLeftOutTerms) {
  const auto cal = calibration(
      "log:\n  imu: {message: \"sensor_accel:0 + sensor_gyro:0\", stage: raw, device_id: "
      "2490378}\n");
  const auto out = dir.path("x.params");
  const auto r = run_cli("export " + cal + " -f px4 -o " + out + " --instance 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = slurp(out);
  EXPECT_NE(text.find("1\t1\tCAL_ACC1_ID\t2490378\t6\n"), std::string::npos) << text;
  EXPECT_NE(text.find("1\t1\tCAL_GYRO1_ID\t2490378\t6\n"), std::string::npos) << text;
  EXPECT_NE(text.find("1\t1\tCAL_ACC1_XOFF\t0.12\t9\n"), std::string::npos) << text;
  EXPECT_EQ(count_of(text, "\tCAL_ACC1_"), 7u);
  EXPECT_EQ(count_of(text, "\tCAL_GYRO1_"), 4u);
  EXPECT_NE(text.find("# left out: accelerometer: non-orthogonality"), std::string::npos);
  EXPECT_NE(text.find("# left out: gyroscope: M"), std::string::npos);
  EXPECT_NE(r.err.find("left out: accelerometer"), std::string::npos) << r.err;
}

TEST_F(AutopilotCli, ArduPilotFileIsNameCommaValue) {
  const auto cal = calibration("");
  const auto out = dir.path("x.param");
  const auto r = run_cli("export " + cal + " -f ardupilot -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = slurp(out);
  EXPECT_NE(text.find("\nINS_ACCOFFS_X,0.12\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nINS_GYROFFS_Z,0.007\n"), std::string::npos) << text;
  EXPECT_EQ(count_of(text, "\nINS_"), 9u);
}

TEST_F(AutopilotCli, RefusalsAreOneLineExitTwoAndWriteNothing) {
  const auto out = dir.path("x.params");
  // PX4 without a device id
  auto r = run_cli("export " + calibration("") + " -f px4 -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no device id for the accelerometer"), std::string::npos) << r.err;
  EXPECT_EQ(count_of(r.err, "\n"), 1u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // raw counts
  const auto counts = dir.write("counts.yaml",
                                "format: plumb-calibration/1\n"
                                "accelerometer:\n"
                                "  input_units: counts\n"
                                "  output_units: g\n"
                                "  bias: [15, -85, 223]\n"
                                "  scale: [6.1e-5, 6.08e-5, 6.06e-5]\n");
  for (const std::string f : {"px4 --device-id 7", "ardupilot"}) {
    r = run_cli("export " + counts + " -f " + f + " -o " + out);
    EXPECT_EQ(r.exit_code, 2) << f;
    EXPECT_NE(r.err.find("calibrated from readings in raw counts"), std::string::npos) << r.err;
    EXPECT_EQ(count_of(r.err, "\n"), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  // corrected readings without the log to compose with
  r = run_cli("export " +
              calibration("log:\n  imu: {message: sensor_combined, stage: corrected, "
                          "device_id: 0}\n") +
              " -f px4 --device-id 7 -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give --log"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // the autopilot flags with another format
  r = run_cli("export " + calibration("") + " -f json --instance 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

// A calibration of PX4-corrected readings composed with the CAL_* parameters a real ULog
// records. The log's values (CAL_ACC0_ID 1310988, CAL_ACC0_XOFF -0.025364171713590622,
// CAL_ACC0_XSCALE 1, SENS_BOARD_ROT 0) were read independently of plumb, from the 'P'
// messages' bytes with Python's struct module.
TEST_F(AutopilotCli, CorrectedReadingsAreComposedWithTheLogsParameters) {
  PLUMB_REQUIRE_DATA(ulog, "px4_ulog/sample_logging_tagged_and_default_params.ulg");
  const auto cal = calibration(
      "log:\n  imu: {message: sensor_combined, stage: corrected, device_id: 1310988}\n");
  const auto out = dir.path("x.params");
  const auto r = run_cli("export " + cal + " -f px4 -o " + out + " --log " + ulog);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = slurp(out);
  EXPECT_NE(text.find("# composed with the log's CAL_ACC0_XOFF"), std::string::npos) << text;
  // o0 + b / s0 = -0.025364171713590622 + 0.12 / 1
  const auto at = text.find("\tCAL_ACC0_XOFF\t");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(text.substr(at + 15)), -0.025364171713590622 + 0.12, 1e-7) << text;
  EXPECT_NE(text.find("1\t1\tCAL_ACC0_ID\t1310988\t6\n"), std::string::npos);
}

TEST_F(AutopilotCli, ALogThatRotatedTheCorrectedReadingsIsRefused) {
  PLUMB_REQUIRE_DATA(ulog, "px4_ulog/sample_log_small.ulg");  // SENS_BOARD_ROT 4
  const auto cal = calibration(
      "log:\n  imu: {message: sensor_combined, stage: corrected, device_id: 2424842}\n");
  const auto out = dir.path("x.params");
  const auto r = run_cli("export " + cal + " -f px4 -o " + out + " --log " + ulog);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("SENS_BOARD_ROT = 4"), std::string::npos) << r.err;
  EXPECT_EQ(count_of(r.err, "\n"), 1u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(AutopilotCli, NoiseWritesBothEkfFilesWithTheDefaults) {
  const auto rec = dir.path("still.csv");
  ASSERT_EQ(run_cli("simulate-still -q -o " + rec + " --hours 0.1 --rate 100 --seed 5").exit_code,
            0);
  const auto px4 = dir.path("ekf.params"), ap = dir.path("ekf.param");
  const auto r = run_cli("noise " + rec + " --px4 " + px4 + " --ardupilot " + ap);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string p = slurp(px4), a = slurp(ap);
  for (const char* name :
       {"EKF2_GYR_NOISE", "EKF2_ACC_NOISE", "EKF2_GYR_B_NOISE", "EKF2_ACC_B_NOISE"})
    EXPECT_EQ(count_of(p, std::string("\t") + name + "\t"), 1u) << name;
  for (const char* name : {"EK3_GYRO_P_NSE", "EK3_ACC_P_NSE", "EK3_GBIAS_P_NSE", "EK3_ABIAS_P_NSE"})
    EXPECT_EQ(count_of(a, std::string("\n") + name + ","), 1u) << name;
  EXPECT_NE(p.find("default 0.015"), std::string::npos) << p;
  EXPECT_NE(r.err.find("(default 0.015)"), std::string::npos) << r.err;
  EXPECT_NE(p.find("lower bound"), std::string::npos);
}

}  // namespace
}  // namespace plumb
