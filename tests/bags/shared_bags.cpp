// The 14 bags and MCAP files of ../shared/data/ros_bags, written by the real tools (rosbag,
// rosbag2, the mcap CLI, rosbag.js): every one is listed, with the topics, message counts
// and rates of its SOURCE.md's reference parse, and the IMU ones read with the accelerometer
// and gyroscope means that parse printed. Skipped when the folder is absent.

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "plumb/io/bag.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

struct Expected {
  const char* file;
  const char* format;  // the start of BagContents::format
  std::size_t topics;
  const char* topic;  // one topic, with its SOURCE.md count and rate
  std::uint64_t messages;
  double rate_hz;
};

class SharedBag : public ::testing::TestWithParam<Expected> {};

TEST_P(SharedBag, ListsTheTopicsOfItsSourceMd) {
  const Expected& e = GetParam();
  PLUMB_REQUIRE_DATA(path, std::string("ros_bags/") + e.file);
  const BagContents c = list_bag_topics(path);
  EXPECT_EQ(c.format.rfind(e.format, 0), 0u) << c.format;
  EXPECT_EQ(c.topics.size(), e.topics);
  EXPECT_TRUE(c.damage.empty()) << c.damage;
  const auto it = std::find_if(c.topics.begin(), c.topics.end(),
                               [&](const BagTopic& t) { return t.name == e.topic; });
  ASSERT_NE(it, c.topics.end()) << e.topic;
  EXPECT_EQ(it->messages, e.messages);
  if (e.rate_hz > 0) EXPECT_NEAR(it->rate_hz, e.rate_hz, 0.05 + 0.003 * e.rate_hz);
}

INSTANTIATE_TEST_SUITE_P(
    RosBags, SharedBag,
    ::testing::Values(
        Expected{"rl_ardrone_test3/test3.bag", "ROS 1 bag (bz2", 2, "/ardrone/imu", 25217, 183.0},
        Expected{"rl_husky_test1/test1.bag", "ROS 1 bag (bz2", 3, "/imu/data", 11865, 30.0},
        Expected{"rl_jackal_test2/test2.bag", "ROS 1 bag (bz2", 2, "/imu/data", 3061, 50.0},
        Expected{"serpent_imu_still/imu_up_10msg.bag", "ROS 1 bag (uncompressed", 1, "/imu", 10, 0},
        Expected{"fuse_turtlebot3_sim/turtlebot3.bag", "ROS 1 bag (bz2", 5, "/imu", 2253, 24.7},
        Expected{"inorbit_fake_mag_ros1/fake_sensors_sample.bag", "ROS 1 bag (uncompressed", 2,
                 "/my_magnetic_field", 10, 0.5},
        Expected{"rosbagjs_turtlesim/example.bag", "ROS 1 bag (uncompressed", 9, "/tf", 2688,
                 125.0},
        Expected{"rosbagjs_turtlesim/example-bz2.bag", "ROS 1 bag (bz2", 9, "/turtle1/pose", 1344,
                 62.5},
        Expected{"rosbagjs_turtlesim/example-lz4.bag", "ROS 1 bag (lz4", 9, "/turtle1/color_sensor",
                 1351, 62.5},
        Expected{"rosbagjs_turtlesim/example-unsorted-chunks.bag", "ROS 1 bag (uncompressed", 1,
                 "foo", 3, 0},
        Expected{"embag_lz4_sensors/test.bag", "ROS 1 bag (lz4", 3, "/base_scan", 5, 10.1},
        Expected{"inorbit_fake_mag_ros2", "rosbag2 folder", 2, "/my_temperature", 17, 1.0},
        Expected{"rosbag2_talker_sqlite3", "rosbag2 folder", 3, "/topic", 10, 2.0},
        Expected{"rosbag2_cdr_test_sqlite3", "rosbag2 folder", 2, "/array_topic", 4, 22.8},
        Expected{"rerun_ros2_sensor_msgs_mcap/rosbag2_2025_09_10-13_03_56_0.mcap",
                 "MCAP (uncompressed", 32, "/rosout", 117, 21.2},
        Expected{"rosbag2_talker_mcap_zstd", "rosbag2 folder", 3, "/rosout", 10, 2.0},
        Expected{"rosbag2_cdr_test_mcap/cdr_test_0.mcap", "MCAP (uncompressed", 2, "/test_topic", 3,
                 19.9}),
    [](const auto& info) {
      std::string n = info.param.file;
      n = n.substr(0, n.find('/'));
      if (std::string(info.param.file).find("example") != std::string::npos)
        n += "_" + std::string(info.param.file).substr(std::string(info.param.file).find('/') + 1);
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

struct ExpectedImu {
  const char* file;
  std::size_t samples;
  double accel[3], gyro[3];  // SOURCE.md's means, as rounded there
  double accel_tol, gyro_tol;
};

class SharedImu : public ::testing::TestWithParam<ExpectedImu> {};

TEST_P(SharedImu, ReadsTheMeansOfItsSourceMd) {
  const ExpectedImu& e = GetParam();
  PLUMB_REQUIRE_DATA(path, std::string("ros_bags/") + e.file);
  const ImuLog log = read_log(path);
  ASSERT_EQ(log.size(), e.samples);
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < log.size(); ++i) {
    a += log.accel_raw[i];
    w += log.gyro_raw[i];
  }
  a /= static_cast<double>(log.size());
  w /= static_cast<double>(log.size());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a[k], e.accel[k], e.accel_tol) << "accel " << k;
    EXPECT_NEAR(w[k], e.gyro[k], e.gyro_tol) << "gyro " << k;
  }
  EXPECT_EQ(log.accel_units, AccelUnits::kMetersPerSecond2);
  EXPECT_EQ(log.gyro_units, GyroUnits::kRadPerSecond);
}

INSTANTIATE_TEST_SUITE_P(
    RosBags, SharedImu,
    ::testing::Values(ExpectedImu{"rl_ardrone_test3/test3.bag",
                                  25217,
                                  {-0.29, 0.168, 9.527},
                                  {0.0012, -0.0003, -0.0012},
                                  0.0005,
                                  0.00005},
                      ExpectedImu{"rl_husky_test1/test1.bag",
                                  11865,
                                  {-0.215, 9.791, 0.079},
                                  {0.0001, -0.0091, -0.0003},
                                  0.0005,
                                  0.00005},
                      ExpectedImu{"rl_jackal_test2/test2.bag",
                                  3061,
                                  {-0.018, -0.187, 9.751},
                                  {-0.0043, -0.0011, 0.0784},
                                  0.0005,
                                  0.00005},
                      ExpectedImu{"fuse_turtlebot3_sim/turtlebot3.bag",
                                  2253,
                                  {0.003, 0.001, 0.0},
                                  {0.0, 0.0, -0.0007},
                                  0.0005,
                                  0.00005},
                      ExpectedImu{"rerun_ros2_sensor_msgs_mcap/rosbag2_2025_09_10-13_03_56_0.mcap",
                                  1,
                                  {0.0, 0.0, 9.81},
                                  {0.1, 0.2, 0.3},
                                  1e-12,
                                  1e-12}),
    [](const auto& info) {
      std::string n = info.param.file;
      n = n.substr(0, n.find('/'));
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

// `plumb noise` streams the real IMU bags: the samples, rate and span of SOURCE.md.
TEST(SharedNoise, NoiseReadsTheSamplesRateAndSpanOfSourceMd) {
  PLUMB_REQUIRE_DATA(husky, "ros_bags/rl_husky_test1/test1.bag");
  plumb::test::TempDir dir;
  auto r = plumb::test::run_cli("noise '" + husky + "' -o '" + dir.path("n.yaml") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(11865 samples, 30.0133 Hz, 395.3 s)"), std::string::npos) << r.out;
  PLUMB_REQUIRE_DATA(drone, "ros_bags/rl_ardrone_test3/test3.bag");
  r = plumb::test::run_cli("noise '" + drone + "' -o '" + dir.path("d.yaml") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(25217 samples, 182.995 Hz, 137.8 s)"), std::string::npos) << r.out;
}

TEST(SharedInspect, InspectListsTheTopicsOfSourceMd) {
  PLUMB_REQUIRE_DATA(husky, "ros_bags/rl_husky_test1/test1.bag");
  const auto r = plumb::test::run_cli("inspect '" + husky + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bag: ROS 1 bag (bz2 chunks)"), std::string::npos) << r.out;
  for (const char* line : {"/imu/data", "sensor_msgs/Imu", "11865", "30.01", "/fix", "989", "2.50"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  EXPECT_NE(r.out.find("samples: 11865, 0.000 - 395.292 s"), std::string::npos) << r.out;
}

TEST(SharedMag, InorbitMagneticFieldAndTemperatureWithZeroStamps) {
  PLUMB_REQUIRE_DATA(ros1, "ros_bags/inorbit_fake_mag_ros1/fake_sensors_sample.bag");
  const ImuLog a = read_log(ros1);
  ASSERT_EQ(a.mag_raw.size(), 10u);
  EXPECT_EQ(a.mag_units, MagUnits::kCounts) << "1.4 T is no field a compass sees: typed-in values";
  EXPECT_NEAR(a.mag_raw[0].x(), 1.4, 1e-12);
  EXPECT_GT(a.mag_t_s.back(), 17.0);  // receive times: the header stamps are all zero
  PLUMB_REQUIRE_DATA(ros2, "ros_bags/inorbit_fake_mag_ros2");
  const ImuLog b = read_log(ros2);
  EXPECT_EQ(b.mag_raw.size(), 17u);
  EXPECT_NEAR(b.mag_t_s.back(), 16.0, 0.05);
}

}  // namespace
}  // namespace plumb::io
