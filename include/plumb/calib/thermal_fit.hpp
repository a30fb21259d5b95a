#pragma once
/// @file
/// Temperature calibration from a still warm-up log: per sensor (gyroscope, accelerometer) and
/// axis, the bias as a polynomial of order 1..3 in (T − T_ref), with its covariance, as PX4's
/// TC_* and ArduPilot's INS_TCAL* parameters hold it. The log is cut into windows whose means
/// are fitted by generalised least squares, the windows' white noise from their own scatter
/// and the bias random walk between them averaged over its restricted likelihood, so the
/// sigma counts both. See docs/thermal.md.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string>

#include "plumb/core/diagnostic.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::calib {

struct ThermalFitOptions {
  int order = 3;                    ///< polynomial order, 1..3 (the autopilots hold 3)
  double window_s = 10.0;           ///< shortest averaging window [s]
  int max_windows = 150;            ///< longer logs get longer windows (the fit is O(windows^3))
  double min_span_k = 10.0;         ///< narrowest temperature sweep fitted [K]
  double still_accel_g = 0.02;      ///< a window whose accelerometer scatter exceeds this moved [g]
  double still_gyro_dps = 1.0;      ///< ... or whose gyroscope scatter exceeds this [deg/s]
  double min_still_fraction = 0.5;  ///< fewer still windows than this: the sensor moved

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// One axis' polynomial b(T) = Σ_k c_k·(T − T_ref)^k.
struct ThermalAxis {
  Eigen::VectorXd coeffs;      ///< c_0..c_order [sensor units / K^k]
  Eigen::MatrixXd covariance;  ///< of coeffs; row and column 0 zero when the fit is relative
  double rmse_before = 0.0;    ///< window means about their (interval) mean [sensor units]
  double rmse_after = 0.0;     ///< window means about the fitted curve [sensor units]
  double bias_walk = 0.0;      ///< sqrt of the walk intensity's weighted mean [units/sqrt(s)]
  double reduced_chi2 = 0.0;   ///< weighted mean over the walk's grid (sigma inflated if > 1)

  /// The curve at `t_c` [degC] (relative fits: the change from T_ref).
  [[nodiscard]] double value_at(double t_c, double t_ref_c) const;
  /// Its standard deviation from `covariance`.
  [[nodiscard]] double sigma_at(double t_c, double t_ref_c) const;
};

/// One sensor's fit, or the reason it was not fitted.
struct ThermalSensor {
  Sensor sensor = Sensor::kGyro;
  bool fitted = false;
  std::string refusal;  ///< one line, when not fitted
  std::string units;    ///< of the coefficients' numerators: "m/s^2" or "rad/s"
  /// True for the accelerometer: a fixed orientation shows the bias' change from T_ref only
  /// (gravity is constant), so c_0 = 0 and the static calibration holds the offset at T_ref.
  bool relative = false;
  int intervals = 0;  ///< still intervals (each its own orientation for the accelerometer)
  std::array<ThermalAxis, 3> axes;
};

/// What fit_thermal() found.
struct ThermalCalibration {
  std::string source;
  int order = 3;
  double t_ref_c = 0.0, t_min_c = 0.0, t_max_c = 0.0;  ///< T_ref = (T_min + T_max) / 2
  double window_s = 0.0;                               ///< the windows' length [s]
  std::size_t windows = 0, still_windows = 0;
  ThermalSensor gyro, accel;
  Diagnostics diagnostics;
};

/// Fits the temperature polynomials of a still log's gyroscope and accelerometer. Throws
/// InputError when the log has no temperature, DataError (one line, the reason) when the
/// sensor moved, the sweep is too narrow for the order, or neither sensor can be fitted.
ThermalCalibration fit_thermal(const io::ImuLog& log, const ThermalFitOptions& options = {});

}  // namespace plumb::calib
