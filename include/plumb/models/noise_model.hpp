#pragma once
/// @file
/// The IMU's noise as a value: white noise and bias random walk of the accelerometer and the
/// gyroscope, the figures a filter (track/) and Kalibr-style tools take, and the per-axis
/// measurement (noise/) they come from.
///
/// Every figure is continuous-time, as Kalibr's imu.yaml keys mean them, in SI units: a noise
/// density N [unit/√Hz] and a random walk K [unit/s/√Hz]. At a sampling rate f the per-sample
/// (discrete-time) sigmas are σ_d = N·√f for the white noise and σ_bd = K/√f for the bias
/// step between samples (Basalt's and OpenVINS's convention).

#include <array>
#include <optional>

namespace plumb::models {

/// The four figures of an IMU noise model and the rate they are meant for; a figure that is
/// not known stays unset.
struct ImuNoiseModel {
  /// Accelerometer white noise [m/s²/√Hz] (Kalibr: accelerometer_noise_density).
  std::optional<double> accel_noise_density;
  /// Accelerometer bias random walk [m/s³/√Hz] (Kalibr: accelerometer_random_walk).
  std::optional<double> accel_random_walk;
  /// Gyroscope white noise [rad/s/√Hz] (Kalibr: gyroscope_noise_density).
  std::optional<double> gyro_noise_density;
  /// Gyroscope bias random walk [rad/s²/√Hz] (Kalibr: gyroscope_random_walk).
  std::optional<double> gyro_random_walk;
  /// Sampling rate the discrete-time sigmas are computed at [Hz] (Kalibr: update_rate).
  std::optional<double> update_rate_hz;

  /// True when at least one of the four noise figures is set.
  [[nodiscard]] bool has_noise_figure() const {
    return accel_noise_density || accel_random_walk || gyro_noise_density || gyro_random_walk;
  }
};

/// The measured noise of one axis, continuous-time, SI units.
struct AxisNoise {
  double noise_density = 0;           ///< white noise [m/s²/√Hz] or [rad/s/√Hz]
  double random_walk = 0;             ///< bias random walk [m/s³/√Hz] or [rad/s²/√Hz]
  bool random_walk_is_bound = false;  ///< the record was too short to see it: an upper bound
  double bias_instability = 0;        ///< B [m/s²] or [rad/s] (flicker floor of the Allan curve)
};

/// The three axes x, y, z of one sensor.
using TriadNoise = std::array<AxisNoise, 3>;

/// The largest of the three axes' white noise [unit/√Hz]: one figure for a sensor (the
/// conservative choice).
double worst_noise_density(const TriadNoise& axes);
/// The largest of the three axes' random walk [unit/s/√Hz].
double worst_random_walk(const TriadNoise& axes);

/// Noise measured axis by axis on a still recording (noise/), for the sensors the log holds.
struct MeasuredImuNoise {
  std::optional<TriadNoise> accel;  ///< accelerometer x, y, z [m/s²/√Hz, m/s³/√Hz, m/s²]
  std::optional<TriadNoise> gyro;   ///< gyroscope x, y, z [rad/s/√Hz, rad/s²/√Hz, rad/s]
  double update_rate_hz = 0;        ///< sampling rate of the recording [Hz]

  /// The model: each figure the largest of the three axes' (unset for a sensor not measured).
  [[nodiscard]] ImuNoiseModel model() const;
};

}  // namespace plumb::models
