#pragma once
/// @file
/// Simulates a still recording for noise characterisation: constant specific force and rate
/// plus, per axis, white noise and a bias random walk of known continuous-time densities, one
/// sample at a time, so a recording of many hours is streamed to a file without being held.
///
/// Noise (Basalt/OpenVINS convention, continuous → discrete at rate f):
///     y_k = value + b_k + σ_c·√f · n_k,     b_{k+1} = b_k + σ_b/√f · n'_k,
/// n, n' standard normal, one generator per sensor and noise kind, seeded from `seed`.
/// The Allan deviation of such data is σ²(τ) = σ_c²/τ + σ_b²·τ/3.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "plumb/core/units.hpp"

namespace plumb::sim {

struct StillOptions {
  std::uint64_t seed = 1;    ///< generators are seeded from this, one per noise source
  double rate_hz = 200.0;    ///< sampling rate [Hz]
  double duration_s = 3600;  ///< length of the recording [s]
  AccelUnits accel_units = AccelUnits::kMetersPerSecond2;  ///< units of the accel figures below
  GyroUnits gyro_units = GyroUnits::kRadPerSecond;         ///< units of the gyro figures below
  Eigen::Vector3d accel_mean{0.0, 0.0, kStandardGravity};  ///< still reading [accel units]
  Eigen::Vector3d gyro_bias{0.002, -0.001, 0.0005};        ///< initial gyro bias [gyro units]
  Eigen::Vector3d accel_noise_density = Eigen::Vector3d::Constant(1.5e-3);  ///< [u/√Hz]
  Eigen::Vector3d accel_bias_walk = Eigen::Vector3d::Constant(1e-4);        ///< [u/s/√Hz]
  Eigen::Vector3d gyro_noise_density = Eigen::Vector3d::Constant(1.5e-4);   ///< [u/√Hz]
  Eigen::Vector3d gyro_bias_walk = Eigen::Vector3d::Constant(2e-6);         ///< [u/s/√Hz]
  /// When > 0, readings are written as integer counts: round(value · counts_per_unit) [1/u].
  double accel_counts_per_unit = 0;
  double gyro_counts_per_unit = 0;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// One simulated sample.
struct StillSample {
  double t_s = 0;         ///< time [s], k / rate
  Eigen::Vector3d accel;  ///< [accel units], or counts
  Eigen::Vector3d gyro;   ///< [gyro units], or counts
};

/// Draws the samples of a still recording one at a time.
class StillSimulator {
 public:
  explicit StillSimulator(const StillOptions& options);
  ~StillSimulator();
  StillSimulator(const StillSimulator&) = delete;
  StillSimulator& operator=(const StillSimulator&) = delete;

  /// Samples the recording holds: ⌊duration · rate⌋.
  [[nodiscard]] std::uint64_t size() const { return total_; }
  /// The next sample; false after the last.
  bool next(StillSample& sample);

 private:
  struct Generators;
  StillOptions o_;
  std::uint64_t total_ = 0, k_ = 0;
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero(), gyro_bias_;
  std::unique_ptr<Generators> gen_;
};

/// Streams a whole recording to `path` as CSV (`t,ax [u],...,gz [u]`, units in the header so
/// readers know them) through a temporary file and a rename. `progress(done, total)` is
/// called every 2^16 rows when given.
void write_still_csv(const StillOptions& options, const std::string& path,
                     const std::function<void(std::uint64_t, std::uint64_t)>& progress = {});

}  // namespace plumb::sim
