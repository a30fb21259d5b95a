#pragma once
/// @file
/// Keeping a calibration true in operation: an error-state Kalman filter on the calibrated
/// stream that tracks the orientation, the gyroscope and accelerometer biases left after the
/// calibration (and with a magnetometer its offset and the local field), says how sure it is,
/// and gives back the calibration with the tracked biases (updated_calibration()). The models
/// and Jacobians: track/filter_model.hpp; the method, choices and figures: docs/track.md.
///
///     plumb::track::Tracker tracker(calibration, options);         // streaming, O(1) memory
///     for (each row) if (tracker.add(t_s, accel_raw, gyro_raw, temp_c)) use(tracker.state());
///     plumb::ImuCalibration updated = plumb::track::updated_calibration(calibration,
///                                                                    tracker.result());
///
/// or plumb::track::track(log, calibration, options) for a whole ImuLog in memory (the
/// function cannot be plumb::track itself: that is the namespace's name).
///
/// Biases are on the calibrated side, in SI units: the calibrated gyroscope reads ω + b_g
/// [rad/s], the calibrated accelerometer f + b_a [m/s²].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/models/imu_calibration.hpp"
#include "plumb/models/noise_model.hpp"
#include "plumb/track/filter_model.hpp"

namespace plumb::track {

struct TrackOptions {
  // Noise figures, continuous time (a Kalibr noise file's keys; set_noise() takes them from
  // one). The defaults are those of a consumer MEMS IMU (MPU-6050 class).
  double gyro_noise_density = 1.0e-3;   ///< white noise [rad/s/√Hz]
  double gyro_random_walk = 2.0e-5;     ///< bias random walk [rad/s²/√Hz]
  double accel_noise_density = 4.0e-3;  ///< white noise [m/s²/√Hz]
  double accel_random_walk = 2.0e-4;    ///< bias random walk [m/s³/√Hz]
  double mag_noise = 0.01;              ///< per-sample white noise, fraction of the field [1]
  double mag_offset_walk = 1.0e-4;      ///< offset random walk [fraction of the field/√s]

  // The prior: how far the calibration's biases may be from the truth (1-sigma).
  double gyro_bias_sigma = 0.02;  ///< [rad/s]
  /// Used when the calibration reports no accelerometer-bias sigma (or
  /// accel_bias_prior_from_calibration is false); docs/track.md says what it costs.
  double accel_bias_sigma = 0.1;  ///< [m/s²]
  /// With a calibration that reports its accelerometer bias's 1-sigma, the prior is that sigma
  /// carried to the calibrated side: the bias is taken to be what the calibration says.
  bool accel_bias_prior_from_calibration = true;
  double mag_offset_sigma = 0.05;  ///< [fraction of the field]
  double yaw_sigma = 3.0;          ///< initial heading without a magnetometer [rad]

  // Filter rates: the nominal state is propagated every sample; covariance, updates and the
  // still gate once a block.
  double block_s = 0.1;  ///< block length [s] (at least one sample)

  // Gating and robust weighting of the accelerometer's gravity direction.
  double still_sigmas = 4.0;  ///< still gate: block means within this many sigma [1]
  double still_hold_s = 0.5;  ///< still this long before zero-rate updates [s]
  /// Unmodelled specific force while still, added to the gravity update's white noise
  /// [m/s²]; 0: none (a still block weighs as its n samples).
  double still_accel_sigma = 0.0;
  /// Slack of the still gate's |a| tests for what the calibration leaves in |a| [m/s²].
  double still_gate_slack = 0.02;
  double motion_accel_sigma = 0.5;  ///< dynamic acceleration while moving [m/s²]
  double zero_rate_sigma = 2.0e-4;  ///< residual rotation while still [rad/s]
  /// Innovations beyond this squared Mahalanobis distance (3 dof) are down-weighted by
  /// d²/gate (a Huber-like weight), so a bump of dynamic acceleration moves the state little.
  double innovation_gate = 11.34;  ///< [1] (χ²₃ 99 %)
  /// A bias component counts as observed while its sigma is below this fraction of the prior's.
  double observed_fraction = 0.5;  ///< [1]

  bool use_magnetometer = true;  ///< with an aligned magnetometer block and readings
  /// Keep every `every`-th state in TrackResult::states (track() only; 0: none kept).
  std::size_t every = 0;

  /// Take the noise figures the model holds (the others stay).
  void set_noise(const models::ImuNoiseModel& noise);
  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// Bits of TrackState::observed: gyroscope bias x, y, z, then accelerometer bias x, y, z.
inline constexpr unsigned kObservedGyro = 0x7, kObservedAccel = 0x38;

/// The filter's estimate at one sample.
struct TrackState {
  double t_s = 0.0;                                            ///< sample time [s]
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();   ///< orientation R_w_b
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();         ///< b_g [rad/s]
  Eigen::Vector3d gyro_bias_sigma = Eigen::Vector3d::Zero();   ///< 1-sigma [rad/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();        ///< b_a [m/s²]
  Eigen::Vector3d accel_bias_sigma = Eigen::Vector3d::Zero();  ///< 1-sigma [m/s²]
  Eigen::Vector3d tilt_sigma_rad = Eigen::Vector3d::Zero();    ///< of δθ about world x, y, z
  Eigen::Vector3d mag_offset = Eigen::Vector3d::Zero();        ///< h [field units]
  double field_norm = 0.0;                                     ///< [field units]
  double field_dip_deg = 0.0;                                  ///< [deg]
  bool still = false;     ///< the still gate passed for the last block
  unsigned observed = 0;  ///< kObservedGyro/kObservedAccel bits of components observed now
};

/// A bias-against-temperature line learned from the whole log: b(T) = b₀ + slope·(T − T₀),
/// on the calibrated side. Fitted to the filter's estimates of observed components, one a
/// block, with equal weights (the estimates are correlated; 1/σ² would favour the late ones).
struct TemperatureLine {
  double reference_temp_c = 0.0;                          ///< T₀: the weighted mean [degC]
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();         ///< b₀ [rad/s or m/s²]
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();        ///< [rad/s/K or m/s²/K]
  Eigen::Vector3d slope_sigma = Eigen::Vector3d::Zero();  ///< formal 1-sigma (see docs)
  double temp_span_c = 0.0;                               ///< max − min temperature seen [K]
};

struct TrackResult {
  std::size_t samples = 0;       ///< accelerometer/gyroscope samples taken
  double start_t_s = 0.0;        ///< time of the first sample [s]
  std::size_t mag_samples = 0;   ///< magnetometer samples used
  std::size_t still_blocks = 0;  ///< blocks that passed the still gate
  std::size_t blocks = 0;        ///< covariance blocks
  std::size_t downweighted = 0;  ///< updates down-weighted by the innovation gate
  TrackState final_state;        ///< the estimate at the last sample
  /// Components observed at some time (kObservedGyro/kObservedAccel bits).
  unsigned observed_ever = 0;
  bool used_magnetometer = false;
  /// With a temperature column spanning at least 1 K.
  std::optional<TemperatureLine> gyro_temperature, accel_temperature;
  std::vector<TrackState> states;  ///< every options.every-th state (track() only)
  std::vector<std::string> warnings;
};

/// The filter, fed sample by sample in constant memory.
class Tracker {
 public:
  /// Needs the calibration's accelerometer and gyroscope blocks (InputError otherwise).
  Tracker(const models::ImuCalibration& calibration, const TrackOptions& options = {});

  /// Takes one accelerometer/gyroscope sample (raw, the calibration's input units; `temp_c`
  /// kNoTemperature without a temperature column). Times must increase (InputError otherwise).
  /// Returns true once the filter has started (from the first sample on).
  bool add(double t_s, const Eigen::Vector3d& accel_raw, const Eigen::Vector3d& gyro_raw,
           double temp_c);
  /// Takes one raw magnetometer sample at `t_s` (used at the next block's update).
  void add_mag(double t_s, const Eigen::Vector3d& mag_raw);

  /// The estimate at the last sample.
  [[nodiscard]] TrackState state() const;
  /// The covariance of the error state (docs: filter_model.hpp's order).
  [[nodiscard]] const StateMatrix& covariance() const { return P_; }
  [[nodiscard]] const NominalState& nominal() const { return x_; }
  /// Everything so far, with the temperature lines (states left empty).
  [[nodiscard]] TrackResult result() const;
  /// The filter's gravity [m/s²] (from the calibration's fit, else standard gravity).
  [[nodiscard]] double gravity() const { return gravity_; }

 private:
  struct LineSums {
    std::array<double, 3> sw{}, st{}, stt{}, sb{}, stb{}, sbb{};
    double tmin = 1e300, tmax = -1e300, t_ref = 0.0;
    std::size_t n = 0;
    void add(double t, const Eigen::Vector3d& b, const Eigen::Vector3d& sigma);
    [[nodiscard]] std::optional<TemperatureLine> line(double duration_s) const;
  };
  void start(const Eigen::Vector3d& accel);
  void start_mag(const Eigen::Vector3d& m_w_est);
  void end_block();
  void propagate_covariance();
  [[nodiscard]] bool still_gate() const;
  /// `correlated`: the measurement's noise is the block's mean gyro noise, whose
  /// cross-covariance with the error state rate_noise_cross_ holds.
  void update(const Eigen::Vector3d& residual, const Eigen::Matrix<double, 3, kStateSize>& H,
              const Eigen::Matrix3d& R, bool robust, bool correlated = false);
  void update_mag();

  models::ImuCalibration calibration_;
  TrackOptions options_;
  double accel_to_si_ = 1.0, gyro_to_si_ = 1.0, gravity_ = 9.80665;
  bool has_mag_model_ = false;
  NominalState x_;
  StateMatrix P_ = StateMatrix::Zero();
  Eigen::Vector3d prior_sigma_g_, prior_sigma_a_;
  bool started_ = false, mag_started_ = false;
  double t_first_ = 0.0, t_last_ = 0.0, block_t0_ = 0.0, still_since_ = -1.0;
  double rate_hz_ = 0.0;                              // running estimate of the sampling rate [Hz]
  Eigen::Vector3d w_last_ = Eigen::Vector3d::Zero();  // calibrated rate of the last sample
  // Block accumulators.
  int block_n_ = 0;
  double block_h_ = 0.0;                             // time propagated in the block [s]
  Eigen::Matrix3d gamma_ = Eigen::Matrix3d::Zero();  // Σ R̂·J_r·h (the δθ–δb_g transition)
  // Σ c·R̂·J_r, c the share of the step's gyro noise that is the block's own samples' (½ for
  // the step from the last block's last sample): how the block's mean gyro noise entered δθ,
  // each sample counted once whatever its interval.
  Eigen::Matrix3d gamma_own_ = Eigen::Matrix3d::Zero();
  // E[δx·vᵀ], v the block's mean gyro noise: the zero-rate update's noise is in δθ already.
  Eigen::Matrix<double, kStateSize, 3> rate_noise_cross_ =
      Eigen::Matrix<double, kStateSize, 3>::Zero();
  Eigen::Vector3d accel_w_sum_ = Eigen::Vector3d::Zero();  // Σ R̂·a (world frame)
  Eigen::Vector3d gyro_sum_ = Eigen::Vector3d::Zero();     // Σ w (calibrated, bias kept)
  double gyro_sq_ = 0.0, accel_norm_sum_ = 0.0, accel_norm_sq_ = 0.0, temp_sum_ = 0.0;
  Eigen::Vector3d mag_sum_ = Eigen::Vector3d::Zero();
  int mag_n_ = 0;
  bool still_ = false;
  unsigned observed_ = 0;
  TrackResult result_;
  LineSums gyro_line_, accel_line_;
};

/// Runs the filter over a whole log (magnetometer samples merged by time). Throws InputError
/// when the log lacks accelerometer or gyroscope readings or the calibration their blocks.
TrackResult track(const io::ImuLog& log, const models::ImuCalibration& calibration,
                  const TrackOptions& options = {});

/// The calibration with the tracked biases at the end of the log (and their 1-sigma) moved
/// into the models' raw-side biases; with a temperature line, the gyroscope's bias_temp and
/// reference temperature (and the accelerometer's temperature model) from it.
models::ImuCalibration updated_calibration(const models::ImuCalibration& calibration,
                                           const TrackResult& result);

}  // namespace plumb::track
