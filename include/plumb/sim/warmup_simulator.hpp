#pragma once
/// @file
/// Simulates a still warm-up for thermal calibration: a sensor at rest in one orientation
/// whose temperature rises as T(t) = T_end + (T_start − T_end)·exp(−t/τ), its gyroscope and
/// accelerometer biases polynomials of the temperature (the truth), plus white noise and a
/// bias random walk (zero at the first sample), each per axis of known density.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "plumb/io/imu_log.hpp"

namespace plumb::sim {

struct WarmupOptions {
  std::uint64_t seed = 1;
  double rate_hz = 50.0;
  double duration_s = 1800.0;
  double temp_start_c = 5.0, temp_end_c = 50.0, temp_tau_s = 900.0;
  /// Specific force the still sensor reads, without its bias [m/s^2].
  Eigen::Vector3d gravity{0.3, -0.2, 9.7999};
  /// Bias truth per axis (rows) as coefficients of (T − poly_ref_c)^k, k = 0..3 (columns).
  double poly_ref_c = 25.0;
  Eigen::Matrix<double, 3, 4> accel_poly, gyro_poly;
  Eigen::Vector3d accel_noise_density = Eigen::Vector3d::Constant(2e-3);   ///< [m/s^2/sqrt(Hz)]
  Eigen::Vector3d accel_bias_walk = Eigen::Vector3d::Constant(2e-5);       ///< [m/s^3/sqrt(Hz)]
  Eigen::Vector3d gyro_noise_density = Eigen::Vector3d::Constant(1.5e-4);  ///< [rad/s/sqrt(Hz)]
  Eigen::Vector3d gyro_bias_walk = Eigen::Vector3d::Constant(2e-6);        ///< [rad/s^2/sqrt(Hz)]

  WarmupOptions();
  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
  /// The true biases at `t_c` [degC].
  [[nodiscard]] Eigen::Vector3d accel_bias(double t_c) const;
  [[nodiscard]] Eigen::Vector3d gyro_bias(double t_c) const;
};

/// The whole recording in memory, in m/s^2, rad/s and degC.
io::ImuLog simulate_warmup(const WarmupOptions& options);

/// The recording as CSV (`t,ax [m/s^2],...,gz [rad/s],temp`), written whole or not at all.
void write_warmup_csv(const WarmupOptions& options, const std::string& path);

}  // namespace plumb::sim
