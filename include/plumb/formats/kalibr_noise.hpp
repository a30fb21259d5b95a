#pragma once
/// @file
/// Kalibr's IMU noise file (`imu.yaml`, read by kalibr_calibrate_imu_camera --imu and by
/// OpenVINS, VINS and ORB-SLAM3 configs), with Kalibr's keys exactly:
///
///     accelerometer_noise_density: ..   # [m/s^2/sqrt(Hz)]  continuous-time white noise
///     accelerometer_random_walk: ..     # [m/s^3/sqrt(Hz)]  continuous-time bias random walk
///     gyroscope_noise_density: ..       # [rad/s/sqrt(Hz)]
///     gyroscope_random_walk: ..         # [rad/s^2/sqrt(Hz)]
///     rostopic: /imu0
///     update_rate: 200.0                # [Hz]
///
/// Kalibr takes one figure per sensor; plumb writes the largest of the three axes (the
/// conservative choice) and lists every axis, the discrete-time sigmas
/// (σ_d = σ_c·√rate, σ_bd = σ_b/√rate) and how they were found in comments.

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace plumb::formats {

/// Noise of one axis, SI units.
struct KalibrAxisNoise {
  double noise_density = 0;           ///< white noise [m/s²/√Hz] or [rad/s/√Hz]
  double random_walk = 0;             ///< bias random walk [m/s³/√Hz] or [rad/s²/√Hz]
  bool random_walk_is_bound = false;  ///< the record was too short to see it: an upper bound
  double bias_instability = 0;        ///< B [m/s²] or [rad/s], for the comments
};

struct KalibrImuNoise {
  std::optional<std::array<KalibrAxisNoise, 3>> accel;  ///< x, y, z
  std::optional<std::array<KalibrAxisNoise, 3>> gyro;   ///< x, y, z
  double update_rate_hz = 0;                            ///< [Hz]
  std::string rostopic = "/imu0";
  std::vector<std::string> header_comments;  ///< lines for the top of the file (no '#')
};

/// The largest of the three axes' figure (what Kalibr's single value is set to).
double kalibr_worst(const std::array<KalibrAxisNoise, 3>& axes, bool random_walk);

/// The file's text. A sensor that is absent is written as a comment, keys left out.
std::string to_kalibr_yaml(const KalibrImuNoise& noise);

/// Writes the file atomically (write_file_atomic), refusing to overwrite an input.
void write_kalibr_yaml(const std::string& path, const KalibrImuNoise& noise,
                       const std::vector<std::string>& inputs = {});

}  // namespace plumb::formats
