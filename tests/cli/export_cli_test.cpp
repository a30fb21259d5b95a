// plumb export on the command line: formats, files written or not, one-line errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "plumb/formats/imu_tk.hpp"
#include "plumb/io/calibration_file.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

class ExportCli : public ::testing::Test {
 protected:
  TempDir dir;
  /// A calibration in physical units (g -> g, deg/s -> rad/s), Kalibr can take it.
  std::string physical() const {
    return dir.write("phys.yaml",
                     "format: plumb-calibration/1\n"
                     "accelerometer:\n"
                     "  input_units: g\n"
                     "  output_units: g\n"
                     "  bias: [0.0009, -0.0052, 0.0136]\n"
                     "  scale: [1.0064, 0.9969, 0.9937]\n"
                     "  nonorthogonality: [-0.0156, 0.0531, 0.0034]\n"
                     "gyroscope:\n"
                     "  input_units: deg/s\n"
                     "  output_units: rad/s\n"
                     "  bias: [1.2, -0.4, 0.6]\n"
                     "  matrix: [[0.01766, 0.00007, -0.00019], [-0.0001, 0.0173, 0.00014], "
                     "[0.00026, -0.00005, 0.01754]]\n");
  }
  std::string counts() const {
    return dir.write("counts.yaml",
                     "format: plumb-calibration/1\n"
                     "accelerometer:\n"
                     "  input_units: counts\n"
                     "  output_units: g\n"
                     "  bias: [15, -85, 223]\n"
                     "  scale: [6.1e-5, 6.08e-5, 6.06e-5]\n"
                     "gyroscope:\n"
                     "  input_units: counts\n"
                     "  output_units: deg/s\n"
                     "  bias: [-427.5, 147.9, -80.7]\n"
                     "  matrix: [[0.0077, 0, 0], [0, 0.0076, 0], [0, 0, 0.0077]]\n");
  }
  static int lines(const std::string& s) {
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
  }
};

TEST_F(ExportCli, EveryFormatToStdoutAndToAFileGiveTheSameText) {
  const std::string cal = physical();
  for (const std::string f : {"c", "json", "kalibr"}) {
    const auto out = run_cli("export " + cal + " --format " + f);
    ASSERT_EQ(out.exit_code, 0) << f << ": " << out.err;
    EXPECT_FALSE(out.out.empty());
    const std::string path = dir.path("out." + f);
    const auto file = run_cli("export " + cal + " --format " + f + " -o " + path);
    ASSERT_EQ(file.exit_code, 0) << file.err;
    EXPECT_TRUE(file.out.empty()) << file.out;
    EXPECT_EQ(test::slurp(path), out.out) << f;
    EXPECT_NE(file.err.find("wrote " + path), std::string::npos) << file.err;
  }
}

TEST_F(ExportCli, CHeaderInDouble) {
  const auto r = run_cli("export " + physical() + " --format c --type double --prefix imu");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("static inline void imu_gyro_correct(const double raw[3], double out[3])"),
            std::string::npos)
      << r.out;
}

TEST_F(ExportCli, KalibrTakesTheNoiseFile) {
  const std::string noise = dir.write("imu.yaml",
                                      "accelerometer_noise_density: 1.47e-03\n"
                                      "accelerometer_random_walk: 9.8e-05\n"
                                      "gyroscope_noise_density: 8.73e-05\n"
                                      "gyroscope_random_walk: 1.75e-06\n"
                                      "rostopic: /imu0\n"
                                      "update_rate: 200.0\n");
  const auto r = run_cli("export " + physical() + " --format kalibr --noise " + noise);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\ngyroscope_noise_density: 8.73e-05 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("model: scale-misalignment"), std::string::npos) << r.out;
  // --noise belongs to kalibr.
  EXPECT_EQ(run_cli("export " + physical() + " --format json --noise " + noise).exit_code, 1);
}

TEST_F(ExportCli, ImuTkWritesTwoFilesOrPrintsBoth) {
  const std::string cal = physical(), base = dir.path("xsens");
  const auto r = run_cli("export " + cal + " --format imu_tk -o " + base);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(base + "_acc.calib"));
  ASSERT_TRUE(std::filesystem::exists(base + "_gyro.calib"));
  const auto c = io::read_calibration(cal);
  const auto acc = formats::read_imu_tk_calib(base + "_acc.calib");
  const auto gyr = formats::read_imu_tk_calib(base + "_gyro.calib");
  EXPECT_LT((acc.matrix() - c.accelerometer->model.matrix()).norm(), 1e-9);
  EXPECT_LT((gyr.matrix() - c.gyroscope->model.matrix).norm(), 1e-9);
  EXPECT_TRUE(test::near_vec(c.accelerometer->model.bias, acc.bias, 1e-12));
  const auto p = run_cli("export " + cal + " --format imu_tk");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto sep1 = p.out.find("# ---- acc.calib"), sep2 = p.out.find("# ---- gyro.calib");
  ASSERT_NE(sep1, std::string::npos) << p.out;
  ASSERT_NE(sep2, std::string::npos) << p.out;
  EXPECT_NE(p.out.find(test::slurp(base + "_acc.calib")), std::string::npos);
  EXPECT_NE(p.out.find(test::slurp(base + "_gyro.calib")), std::string::npos);
}

TEST_F(ExportCli, UnknownFormatIsABadCommandLine) {
  const std::string out = dir.path("out.x");
  const auto r = run_cli("export " + physical() + " --format xml -o " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("xml"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(ExportCli, MissingFileIsOneLineExitTwoAndNoOutput) {
  const std::string out = dir.path("out.h");
  const auto r = run_cli("export " + dir.path("nope.yaml") + " --format c -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "plumb: " + dir.path("nope.yaml") + ": cannot open: No such file or directory\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(ExportCli, KalibrOfRawCountsIsRefusedInOneLineWithNoOutput) {
  const std::string out = dir.path("imu.yaml");
  const auto r = run_cli("export " + counts() + " --format kalibr -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("plumb apply"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(r.out.empty());
}

TEST_F(ExportCli, CalibrationWithoutTheSensorAFormatNeedsIsExitTwo) {
  const std::string mag_only = dir.write("mag.yaml",
                                         "format: plumb-calibration/1\n"
                                         "magnetometer:\n"
                                         "  input_units: counts\n"
                                         "  offset: [1, 2, 3]\n"
                                         "  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
                                         "  field_norm: 1\n"
                                         "  aligned_to_accelerometer: false\n");
  for (const std::string f : {"kalibr", "imu_tk"}) {
    const std::string out = dir.path("out_" + f);
    const auto r = run_cli("export " + mag_only + " --format " + f + " -o " + out);
    EXPECT_EQ(r.exit_code, 2) << f;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_FALSE(std::filesystem::exists(out + "_acc.calib"));
  }
  // The C header and JSON take any sensor.
  const auto c = run_cli("export " + mag_only + " --format c");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("plumb_mag_correct"), std::string::npos);
  EXPECT_EQ(c.out.find("plumb_accel_correct"), std::string::npos);
}

TEST_F(ExportCli, RefusesToWriteOverTheCalibration) {
  const std::string cal = physical();
  const std::string before = test::slurp(cal);
  const auto r = run_cli("export " + cal + " --format json -o " + cal);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(test::slurp(cal), before);
}

}  // namespace
}  // namespace plumb
