#pragma once
/// @file
/// A still recording's noise (white noise density N, bias random walk K; noise_model.hpp) as
/// the IMU noise parameters of PX4's EKF2 and ArduPilot's EKF3.
///
/// Both filters add per prediction step of dt (PX4 src/modules/ekf2/EKF/covariance.cpp,
/// ArduPilot libraries/AP_NavEKF3/AP_NavEKF3_core.cpp CovariancePrediction; docs/drone_logs.md
/// cites the lines):
///
///     delta-angle variance   (dt·σ_g)²      delta-velocity variance   (dt·σ_a)²
///     gyro bias variance     (dt·q_g)²      accel bias variance       (dt·q_a)²
///
/// A white rate of density N integrated over dt has variance N²·dt, and a bias random walk K
/// grows by K²·dt per step, so σ = N/√dt and q = K/√dt: each figure is the Allan figure times
/// √(prediction rate). One figure per sensor: the largest axis. The bench figure is a lower
/// bound (vibration in flight adds to it).

#include <string>
#include <vector>

#include "plumb/formats/autopilot_params.hpp"
#include "plumb/models/noise_model.hpp"

namespace plumb::formats {

/// One EKF parameter: the value written (clamped to the definition's range) and how it came.
struct EkfNoiseParam {
  std::string name;                                  ///< "EKF2_GYR_NOISE", "EK3_GYRO_P_NSE", ...
  std::string unit;                                  ///< the definition's unit
  double value = 0.0;                                ///< written [unit]
  double converted = 0.0;                            ///< the conversion before clamping [unit]
  double min = 0.0, max = 0.0, default_value = 0.0;  ///< the definition's
  bool clamped = false;
  bool upper_bound = false;  ///< from a random walk the record was too short to see
  std::string from;          ///< e.g. "N = 1.2e-4 rad/s/sqrt(Hz) * sqrt(100 Hz)"
};

struct EkfNoise {
  std::string filter;        ///< "PX4 EKF2", "ArduPilot EKF3"
  double prediction_hz = 0;  ///< the rate the conversion assumed
  std::vector<EkfNoiseParam> params;
};

/// PX4's EKF2 at its prediction period (EKF2_PREDICT_US, default 10000 µs).
EkfNoise px4_ekf2_noise(const models::MeasuredImuNoise& noise, double predict_period_s = 0.01);
/// ArduPilot's EKF3 at its step (EKF_TARGET_DT, 12 ms; a multiple of the main loop's period).
EkfNoise ardupilot_ekf3_noise(const models::MeasuredImuNoise& noise, double step_s = 0.012);

/// The parameters to write.
std::vector<AutopilotParam> params_of(const EkfNoise& e);
/// Comment lines for the file: each parameter's conversion, clamping and default.
std::vector<std::string> ekf_noise_notes(const EkfNoise& e);

}  // namespace plumb::formats
