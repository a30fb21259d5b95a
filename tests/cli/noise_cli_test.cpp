// plumb noise and plumb simulate-still, end to end: files written, Kalibr keys, refusals.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>

#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

class NoiseCli : public ::testing::Test {
 protected:
  TempDir dir;
};

TEST_F(NoiseCli, SimulateStillThenNoiseWritesKalibrCsvAndPlot) {
  const std::string rec = dir.path("still.csv"), yaml = dir.path("imu.yaml"),
                    csv = dir.path("adev.csv"), svg = dir.path("adev.svg");
  auto sim = run_cli("simulate-still -q -o " + rec + " --hours 0.25 --rate 100 --seed 3");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto r = run_cli("noise " + rec + " -o " + yaml + " --csv " + csv + " --plot " + svg +
                   " --rostopic /cam0/imu");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("gyro z"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("gyroscope units: rad/s (from the column names)"), std::string::npos)
      << r.err;
  const YAML::Node y = YAML::LoadFile(yaml);
  // The simulator's defaults: accel 1.5e-3 m/s^2/sqrt(Hz), gyro 1.5e-4 rad/s/sqrt(Hz); the
  // file holds the largest axis, so allow a few % above.
  EXPECT_NEAR(y["accelerometer_noise_density"].as<double>() / 1.5e-3, 1.0, 0.05);
  EXPECT_NEAR(y["gyroscope_noise_density"].as<double>() / 1.5e-4, 1.0, 0.05);
  EXPECT_GT(y["accelerometer_random_walk"].as<double>(), 0);
  EXPECT_GT(y["gyroscope_random_walk"].as<double>(), 0);
  EXPECT_EQ(y["rostopic"].as<std::string>(), "/cam0/imu");
  EXPECT_DOUBLE_EQ(y["update_rate"].as<double>(), 100.0);
  const std::string text = test::slurp(yaml);
  EXPECT_NE(text.find("sigma_d = noise_density * sqrt(update_rate)"), std::string::npos);
  const std::string table = test::slurp(csv);
  EXPECT_EQ(table.rfind("tau_s,accel_x_adev [m/s^2]", 0), 0u) << table.substr(0, 200);
  const std::string plot = test::slurp(svg);
  EXPECT_EQ(plot.rfind("<?xml", 0), 0u);
  EXPECT_NE(plot.find("<polyline"), std::string::npos);
  EXPECT_EQ(plot.find("href"), std::string::npos) << "self-contained";
  EXPECT_EQ(plot.find("<script"), std::string::npos);
}

// One file per sensor, imu_tk's headerless `t x y z`, streamed in step, gives exactly the
// figures of the same samples in one log; files that disagree are refused with the line.
TEST_F(NoiseCli, PerSensorFilesGiveTheSameFiguresAsOneLog) {
  const std::string rec = dir.path("still.csv");
  ASSERT_EQ(run_cli("simulate-still -q -o " + rec + " --hours 0.1 --rate 100 --seed 5").exit_code,
            0);
  std::istringstream in(test::slurp(rec));
  std::string line, acc, gyr, acc_bad;
  std::getline(in, line);  // header
  int n = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 7u);
    acc += f[0] + " " + f[1] + " " + f[2] + " " + f[3] + "\n";
    gyr += f[0] + " " + f[4] + " " + f[5] + " " + f[6] + "\n";
    // A copy whose 100th timestamp is off by a millisecond.
    acc_bad += (n == 99 ? std::to_string(std::stod(f[0]) + 1e-3) : f[0]) + " " + f[1] + " " + f[2] +
               " " + f[3] + "\n";
    ++n;
  }
  const auto a = dir.write("acc.txt", acc), g = dir.write("gyr.txt", gyr);
  const auto one = run_cli("noise " + rec + " -o " + dir.path("one.yaml"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = run_cli("noise --accel " + a + " --gyro " + g +
                           " --acc-units m/s^2 --gyro-units rad/s -o " + dir.path("two.yaml"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const YAML::Node y1 = YAML::LoadFile(dir.path("one.yaml")),
                   y2 = YAML::LoadFile(dir.path("two.yaml"));
  for (const char* key : {"accelerometer_noise_density", "accelerometer_random_walk",
                          "gyroscope_noise_density", "gyroscope_random_walk", "update_rate"})
    EXPECT_NEAR(y2[key].as<double>(), y1[key].as<double>(), 1e-6 * y1[key].as<double>()) << key;
  const auto bad = dir.write("acc_bad.txt", acc_bad);
  const auto r = run_cli("noise --accel " + bad + " --gyro " + g +
                         " --acc-units m/s^2 --gyro-units rad/s -o " + dir.path("bad.yaml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("gyr.txt:100: timestamp"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path("bad.yaml")));
}

TEST_F(NoiseCli, GapIsRefusedWithTheLineOrSplitOnRequest) {
  std::string text = "t,gx,gy,gz\n";
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 0.01 + (i >= 1500 ? 5.0 : 0.0);
    text += std::to_string(t) + "," + std::to_string((i * 7919) % 13 * 1e-3) + "," +
            std::to_string((i * 31) % 7 * 1e-3) + "," + std::to_string((i * 104729) % 11 * 1e-3) +
            "\n";
  }
  const auto log = dir.write("gap.csv", text);
  auto r = run_cli("noise " + log + " --gyro-units rad/s -o " + dir.path("imu.yaml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(log + ":1502: gap of 5.01 s"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path("imu.yaml")));
  r = run_cli("noise " + log + " --gyro-units rad/s --split-gaps -o " + dir.path("imu.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 gaps in the timestamps"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("2 pieces"), std::string::npos) << r.out;
}

TEST_F(NoiseCli, RawCountsWithoutAScaleAreRefused) {
  const std::string rec = dir.path("counts.csv");
  ASSERT_EQ(run_cli("simulate-still -q -o " + rec +
                    " --hours 0.02 --acc-lsb-per-g 16384 --gyro-lsb-per-dps 131")
                .exit_code,
            0);
  auto r = run_cli("noise -q " + rec);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--acc-lsb-per-g"), std::string::npos) << r.err;
  r = run_cli("noise -q " + rec + " --acc-lsb-per-g 16384 --gyro-lsb-per-dps 131");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace plumb
