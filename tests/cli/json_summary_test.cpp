// `--json` on calibrate and noise: one JSON object on stdout whatever the outcome, its
// exit_code agreeing with the process's, the figures of a success, the error of a failure.
// Read back with yaml-cpp (JSON is YAML).

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

YAML::Node parse(const std::string& json) {
  try {
    return YAML::Load(json);
  } catch (const YAML::Exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << json;
    return {};
  }
}

TEST(JsonSummary, CalibrateSuccessHoldsTheFiguresAndWhatWasWritten) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), out = dir.path("calib.yaml");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --seed 5").exit_code, 0);
  const auto r = run_cli("calibrate -q --json " + rec + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "-q: nothing on stderr: " << r.err;
  const YAML::Node j = parse(r.out);
  EXPECT_EQ(j["command"].as<std::string>(), "calibrate");
  EXPECT_EQ(j["exit_code"].as<int>(), 0);
  EXPECT_EQ(j["status"].as<std::string>(), "ok");
  EXPECT_TRUE(j["error"].IsNull());
  EXPECT_EQ(j["log"]["source"].as<std::string>(), rec);
  EXPECT_GT(j["log"]["samples"].as<int>(), 1000);
  ASSERT_TRUE(j["written"].IsSequence());
  ASSERT_EQ(j["written"].size(), 1u);
  EXPECT_EQ(j["written"][0].as<std::string>(), out);
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_TRUE(j["warnings"].IsSequence());
  const YAML::Node acc = j["calibration"]["accelerometer"];
  ASSERT_TRUE(acc.IsMap()) << r.out;
  EXPECT_EQ(acc["fit"]["poses"].as<int>(), 24);
  EXPECT_LT(acc["fit"]["rmse_after"].as<double>(), acc["fit"]["rmse_before"].as<double>());
  EXPECT_EQ(acc["sigma"]["scale"].size(), 3u);
  EXPECT_GT(acc["sigma"]["scale"][0].as<double>(), 0.0);
  EXPECT_EQ(acc["scale"].size(), 3u);
  EXPECT_TRUE(j["calibration"]["gyroscope"]["fit"]["residual_after_deg"].IsScalar());
}

// The gyroscope's model choice (the default, --gyro-model auto) is in the summary; an explicit
// model makes none.
TEST(JsonSummary, GyroModelChoiceIsInTheSummaryUnlessTheModelIsGiven) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), out = dir.path("calib.yaml");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --seed 5 --gyro-noise 0.005").exit_code, 0);
  const auto r = run_cli("calibrate -q --json " + rec + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node table = parse(r.out)["gyro_model_choice"];
  ASSERT_TRUE(table.IsSequence()) << r.out;
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table[0]["model"].as<std::string>(), "matrix");
  EXPECT_EQ(table[3]["model"].as<std::string>(), "g-sensitive + fitted bias");
  int chosen = 0;
  for (const auto& row : table) {
    chosen += row["chosen"].as<bool>() ? 1 : 0;
    EXPECT_GT(row["rmse_held_out"].as<double>(), 0.0);
  }
  EXPECT_EQ(chosen, 1);
  EXPECT_TRUE(table[0]["t_vs_simplest"].IsNull());
  EXPECT_TRUE(table[1]["t_vs_simplest"].IsScalar());
  const auto m = run_cli("calibrate -q --json --gyro-model matrix " + rec + " -o " + out);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_FALSE(parse(m.out)["gyro_model_choice"]) << m.out;
  EXPECT_EQ(YAML::LoadFile(out)["gyroscope"]["model"].as<std::string>(), "matrix");
}

TEST(JsonSummary, CalibrateFailureHoldsTheErrorAndNoCalibration) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), out = dir.path("calib.yaml");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --poses 7").exit_code, 0);
  const auto r = run_cli("calibrate -q --json " + rec + " -o " + out);
  EXPECT_EQ(r.exit_code, 3);
  const YAML::Node j = parse(r.out);
  EXPECT_EQ(j["exit_code"].as<int>(), 3);
  EXPECT_EQ(j["status"].as<std::string>(), "unsupported");
  EXPECT_EQ("plumb: " + j["error"].as<std::string>() + "\n", r.err);
  EXPECT_FALSE(j["calibration"]) << r.out;
  EXPECT_EQ(j["written"].size(), 0u);
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(JsonSummary, CalibrateBadInputIsStatusBadInput) {
  TempDir dir;
  const auto log = dir.write("log.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1.2.3\n");
  const auto r = run_cli("calibrate --json " + log);
  EXPECT_EQ(r.exit_code, 2);
  const YAML::Node j = parse(r.out);
  EXPECT_EQ(j["status"].as<std::string>(), "bad_input");
  EXPECT_NE(j["error"].as<std::string>().find(":4: column 'az': not a number"), std::string::npos);
  EXPECT_FALSE(j["log"]) << "no log was read";
}

TEST(JsonSummary, CompareWithJsonIsAUsageError) {
  const auto r = run_cli("calibrate x.csv --json --compare y.yaml");
  EXPECT_EQ(r.exit_code, 1);
}

TEST(JsonSummary, NoiseHoldsEveryAxisAndTheKalibrFile) {
  TempDir dir;
  const std::string rec = dir.path("still.csv"), out = dir.path("imu.yaml");
  ASSERT_EQ(run_cli("simulate-still -q -o " + rec + " --hours 0.1 --rate 100 --seed 3").exit_code,
            0);
  const auto r = run_cli("noise -q --json " + rec + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node j = parse(r.out);
  EXPECT_EQ(j["command"].as<std::string>(), "noise");
  EXPECT_EQ(j["status"].as<std::string>(), "ok");
  EXPECT_EQ(j["written"][0].as<std::string>(), out);
  const YAML::Node axes = j["noise"]["axes"];
  ASSERT_TRUE(axes.IsSequence()) << r.out;
  ASSERT_EQ(axes.size(), 6u);
  EXPECT_EQ(axes[0]["name"].as<std::string>(), "accel x");
  EXPECT_EQ(axes[5]["unit"].as<std::string>(), "rad/s");
  for (const auto& a : axes) {
    EXPECT_GT(a["white"].as<double>(), 0.0);
    EXPECT_GT(a["white_sigma"].as<double>(), 0.0);
    EXPECT_TRUE(a["random_walk_is_bound"].IsScalar());
  }
}

}  // namespace
}  // namespace plumb

namespace plumb {
namespace {

// End to end: a recording with a quadratic accelerometer, `--acc-model auto` picks
// the quadratic model, says so in the JSON table and the YAML, and `apply` uses it.
TEST(JsonSummary, AutoModelChoiceIsInTheSummaryAndTheFile) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), out = dir.path("calib.yaml");
  ASSERT_EQ(
      run_cli("simulate -q --acc-effect quadratic --shuffle --poses 30 -o " + rec + " --seed 3")
          .exit_code,
      0);
  const auto r = run_cli("calibrate -q --json --acc-model auto " + rec + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node j = parse(r.out);
  const YAML::Node table = j["accel_model_choice"];
  ASSERT_TRUE(table.IsSequence()) << r.out;
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table[0]["model"].as<std::string>(), "linear");
  EXPECT_EQ(table[1]["model"].as<std::string>(), "quadratic");
  EXPECT_TRUE(table[1]["chosen"].as<bool>()) << r.out;
  EXPECT_LT(table[1]["rmse_held_out"].as<double>(), 0.5 * table[0]["rmse_held_out"].as<double>());
  EXPECT_TRUE(table[3]["rmse_fit"].IsNull());  // temperature: no temperature column
  EXPECT_FALSE(table[3]["failure"].IsNull());
  const YAML::Node acc = j["calibration"]["accelerometer"];
  EXPECT_EQ(acc["model"].as<std::string>(), "quadratic");
  EXPECT_EQ(acc["quadratic"].size(), 3u);
  EXPECT_EQ(acc["sigma"]["quadratic"].size(), 3u);
  EXPECT_NEAR(acc["quadratic"][2].as<double>(), 0.004,
              4 * acc["sigma"]["quadratic"][2].as<double>());
  EXPECT_TRUE(acc["fit"]["rmse_held_out"].IsScalar());
  const YAML::Node file = YAML::LoadFile(out);
  EXPECT_EQ(file["accelerometer"]["model"].as<std::string>(), "quadratic");
  const std::string corrected = dir.path("corrected.csv");
  const auto a = run_cli("apply -q " + out + " " + rec + " -o " + corrected);
  EXPECT_EQ(a.exit_code, 0) << a.err;
  EXPECT_TRUE(std::filesystem::exists(corrected));
}

}  // namespace
}  // namespace plumb
