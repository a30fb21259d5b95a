#pragma once
/// @file
/// Simulates a calibration recording: a still start, then still poses joined by smooth hand
/// rotations, read through known accelerometer and gyroscope error models with white noise
/// and bias random walk. The ground truth for every test.
///
/// Frames: `R_w_b` maps body (sensor) vectors into the world frame, world z up. A still
/// accelerometer reads the specific force f_b = R_w_bᵀ·(0, 0, g): +g on an axis pointing up.
/// Rotation between poses: R_w_b(t) = R_w_a·Exp(s(t)·φ) with s the minimum-jerk profile
/// 10τ³ − 15τ⁴ + 6τ⁵, so the body rate is exactly ω_b = ṡ(t)·φ.
///
/// Noise (Basalt/OpenVINS convention): white noise of continuous density σ_c [unit/√Hz] adds
/// σ_c·√rate per sample; the bias random walk σ_b [unit/s/√Hz] steps by σ_b/√rate per sample.
/// Both are applied on the calibrated side, in the output units, before the inverse model.

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/models/accel_model.hpp"
#include "plumb/models/gyro_model.hpp"

namespace plumb::sim {

struct ProtocolOptions {
  std::uint64_t seed = 1;  ///< every noise source draws from its own generator seeded from this
  double rate_hz = 100.0;  ///< sampling rate [Hz]
  double still_start_s = 30.0;       ///< still start [s]
  int poses = 24;                    ///< still poses including the still start
  double hold_s = 4.0;               ///< hold of each later pose [s]
  double move_s = 2.0;               ///< each rotation between poses [s]
  double gravity = 1.0;              ///< |g| in the accelerometer's output units
  models::AccelModel accel;          ///< truth: raw = accel.invert(f_b)
  models::GyroModel gyro;            ///< truth: raw = gyro.invert(w_b); rates in gyro output units
  double accel_noise_density = 0.0;  ///< [accel out units/√Hz]
  double accel_bias_walk = 0.0;      ///< [accel out units/s/√Hz]
  double gyro_noise_density = 0.0;   ///< [gyro out units/√Hz]
  double gyro_bias_walk = 0.0;       ///< [gyro out units/s/√Hz]
  double timestamp_jitter = 0.0;     ///< uniform jitter of each timestamp, fraction of a period
  bool quantize = false;             ///< round raw readings to integers (counts)
  bool with_gyro = true;
  /// Warm-up: the sensor's temperature T(t) = temp_end_c + (temp_start_c − temp_end_c)·
  /// exp(−t/temp_tau_s), written as the log's temperature column and fed to the models (a
  /// temperature accelerometer model, a gyroscope's bias_temp). NaN: no temperature column.
  double temp_start_c = std::numeric_limits<double>::quiet_NaN();
  double temp_end_c = 35.0;  ///< [degC]
  double temp_tau_s = 60.0;  ///< [s]
  /// Visit the poses in a random order (drawn from the seed) instead of the spiral's, whose
  /// gravity direction drifts steadily over the recording, as a person's hardly does.
  bool shuffle_poses = false;
  /// Keep the truth of every sample (ProtocolRecording::truth_*): what a filter is checked
  /// against (tests/track/).
  bool record_truth = false;
  /// A slow continuous tumble after the last pose [s]: R_w_b(t) = R_last·Rz(α t)·Rx(β t)·Rz(γ t)
  /// with incommensurate rates, which sweeps every gravity direction in about a minute. With
  /// poses = 0 the recording is the tumble alone (no still start, no poses).
  double tumble_s = 0.0;
  double tumble_rate_dps = 25.0;  ///< typical body rate of the tumble [deg/s]
  /// RMS linear acceleration of the hand during the tumble, per world axis: smooth (a few
  /// sinusoids of 0.2-1.3 Hz) [accel output units].
  double hand_accel = 0.0;
  /// Poses whose up direction (body frame) lies within avoid_deg of avoid_up are left out
  /// (poses that miss a direction); zero: none.
  Eigen::Vector3d avoid_up = Eigen::Vector3d::Zero();
  double avoid_deg = 60.0;
  /// Each later hold lasts hold_s ± hold_spread_s, drawn uniformly: people hold for 1-3 s,
  /// not for exactly 2 [s].
  double hold_spread_s = 0.0;
  /// Slow turns: the last slow_turn_poses poses are those whose up direction is nearest
  /// slow_turn_up, each reached from the one before by a turn whose peak body rate is
  /// slow_turn_dps (lasting as long as that takes) instead of a move of move_s.
  int slow_turn_poses = 0;
  Eigen::Vector3d slow_turn_up = -Eigen::Vector3d::UnitZ();
  double slow_turn_dps = 15.0;
  /// Every move passes, turning at slow_turn_dps at its peak, through an orientation with
  /// this body direction up (never held there): turns that cover a direction the holds
  /// avoid. Zero: moves go straight from pose to pose.
  Eigen::Vector3d turn_via_up = Eigen::Vector3d::Zero();

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

struct ProtocolRecording {
  io::ImuLog log;                                ///< the simulated log (raw readings)
  std::vector<Eigen::Quaterniond> orientations;  ///< R_w_b of each pose
  std::vector<std::pair<double, double>> holds;  ///< [begin, end) time of each still pose [s]
  // With ProtocolOptions::record_truth, one entry a sample:
  std::vector<Eigen::Quaterniond> truth_q_w_b;    ///< R_w_b
  std::vector<Eigen::Vector3d> truth_gyro_walk;   ///< bias random walk [gyro output units]
  std::vector<Eigen::Vector3d> truth_accel_walk;  ///< bias random walk [accel output units]
};

/// The recording described by `options`.
ProtocolRecording simulate_protocol(const ProtocolOptions& options);

/// Well-spread gravity directions for n poses (a Fibonacci sphere rotated by the seed).
std::vector<Eigen::Vector3d> spread_directions(int n, std::uint64_t seed);

/// Writes a log as CSV with a header (`t,ax,ay,az,gx,gy,gz[,temp]`), atomically.
void write_log_csv(const io::ImuLog& log, const std::string& path);

}  // namespace plumb::sim
