#pragma once
/// @file
/// Simulates a magnetometer tumble: the sensor turned smoothly through all orientations
/// while an accelerometer and a magnetometer log, read through known hard- and soft-iron
/// errors and a known rotation between the two sensors. The ground truth of the
/// magnetometer tests.
///
/// Frames: `R_w_b` maps accelerometer-frame (body) vectors into the world frame, world x
/// north, z up. The world field is r·(cos I, 0, −sin I) (I the dip, positive below the
/// horizon), so the field in the accelerometer frame is b_a = R_w_bᵀ·f_w and the
/// accelerometer reads f_b = R_w_bᵀ·(0, 0, g) (no linear acceleration: the sensor turns
/// about its own centre). The magnetometer frame is rotated by R_a_m (mag -> accel):
///
///     m_raw = A⁻¹ · R_a_mᵀ · (b_a + n) + h,
///
/// A the symmetric positive-definite soft-iron correction, h the hard-iron offset, n white
/// noise of standard deviation `noise` per sample and axis (a per-sample figure: a density
/// σ_c [unit/√Hz] gives σ_c·√rate), plus, with probability `spike_fraction`, a spike of
/// length `spike_size` in a random direction. The calibration that undoes this is
/// MagModel{h, R_a_m·A} in the accelerometer frame, MagModel{h, A} in the magnetometer's.
///
/// Orientation path: R_w_b(t) = Rz(α t)·Rx(β t + β0)·Rz(γ t) with incommensurate rates, which
/// sweeps every direction of gravity and of the field; kOneAxis turns about the vertical
/// only (the field then traces a cone: a circle of raw readings).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/models/mag_model.hpp"

namespace plumb::sim {

struct MagTumbleOptions {
  enum class Motion { kTumble, kOneAxis };
  std::uint64_t seed = 1;     ///< each noise source draws from its own generator seeded from this
  double rate_hz = 50.0;      ///< accelerometer and magnetometer rate [Hz]
  double duration_s = 120.0;  ///< length of the recording [s]
  /// Magnetometer timestamps lag the accelerometer's by this much [s] (0: same instants).
  double mag_time_offset_s = 0.0;
  double field_norm = 1.0;  ///< |field| on the calibrated side [field units]
  double dip_deg = 60.0;    ///< inclination below the horizon [deg]
  Eigen::Vector3d offset = Eigen::Vector3d(6000, -400, 3500);  ///< h [raw units]
  /// A, symmetric positive definite [field units per raw unit]; default: radii 700..1600.
  Eigen::Matrix3d soft_iron = Eigen::Vector3d(1.0 / 700, 1.0 / 1100, 1.0 / 1600).asDiagonal();
  Eigen::Matrix3d R_a_m = Eigen::Matrix3d::Identity();  ///< magnetometer -> accelerometer frame
  double noise = 0.0;           ///< white noise per sample and axis [field units]
  double spike_fraction = 0.0;  ///< probability of a spike per sample [1]
  double spike_size = 0.3;      ///< length of a spike [field units]
  double accel_noise = 0.0;     ///< accelerometer white noise per sample and axis [g]
  bool quantize = false;        ///< round raw magnetometer readings to integers (counts)
  Motion motion = Motion::kTumble;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

struct MagTumbleRecording {
  io::ImuLog log;              ///< accelerometer in g (ideal), magnetometer raw
  models::MagModel truth;      ///< h and R_a_m·A (aligned to the accelerometer)
  models::MagModel truth_mag;  ///< h and A (the magnetometer's own frame)
  std::vector<bool> spike;     ///< which magnetometer samples carry a spike
};

/// The recording described by `options`.
MagTumbleRecording simulate_mag_tumble(const MagTumbleOptions& options);

}  // namespace plumb::sim
