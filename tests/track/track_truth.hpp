#pragma once
// A simulated recording with its truth and the tracking filter run over it, shared by the
// tracking tests: the calibration handed to the filter is the identity (optionally reporting
// its accelerometer bias's sigma), the truth's biases a draw from the filter's prior, the noise
// at the filter's figures.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "plumb/core/rotation.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/sim/random.hpp"
#include "plumb/track/tracker.hpp"

namespace plumb::test {

struct TruthSetup {
  std::uint64_t seed = 1;
  int poses = 12;
  double still_start_s = 20.0, hold_s = 4.0, move_s = 2.0, rate_hz = 100.0;
  double temp_start_c = std::numeric_limits<double>::quiet_NaN();
  double temp_tau_s = 60.0;  ///< warm-up time constant [s]
  /// The simulated gyro bias walk when >= 0; else the filter's figure [rad/s²/√Hz].
  double sim_gyro_walk = -1.0;
  Eigen::Vector3d gyro_bias_temp = Eigen::Vector3d::Zero();  ///< truth [rad/s/K], T₀ = 35
  /// The truth's noise figures are options'; the filter is given them times this (1: told
  /// the truth; 0.5 or 2: noise misstated).
  double filter_noise_scale = 1.0;
  track::TrackOptions options;
  /// When > 0, the calibration handed to the filter reports this accelerometer-bias 1-sigma
  /// [m/s²] (the filter's prior then) and the truth's bias is drawn from it; else the truth is
  /// drawn from options.accel_bias_sigma, the prior without one (0.1 m/s² by default, where the
  /// accelerometer bias is overconfident: docs/track.md, "Consistency off the tuned grade").
  double calibration_accel_bias_sigma = 0.0;
  std::size_t check_every = 10;  ///< samples between checks
};

struct TruthCheck {
  double t_s = 0.0;
  Eigen::Matrix<double, 9, 1> error;  ///< δθ (world, yaw aligned at the start), b_g, b_a
  Eigen::Matrix<double, 9, 9> P;      ///< the filter's covariance of the same
};

struct TruthRun {
  std::vector<TruthCheck> checks;
  track::TrackResult result;
  track::StateMatrix final_P;
  models::ImuCalibration calibration;       ///< what the filter was given
  Eigen::Vector3d truth_gyro_bias;          ///< the truth model's constant bias [rad/s]
  Eigen::Matrix<double, 9, 1> final_truth;  ///< 0, b_g, b_a at the last sample
  double converged_s = 0.0;                 ///< after the still start and three poses
};

inline models::ImuCalibration identity_calibration() {
  models::ImuCalibration c;
  c.accelerometer.emplace();
  c.accelerometer->model.input_units = AccelUnits::kG;
  c.accelerometer->model.output_units = AccelUnits::kG;
  c.gyroscope.emplace();
  return c;
}

inline sim::ProtocolOptions protocol_of(const TruthSetup& s) {
  sim::ProtocolOptions p;
  p.seed = s.seed;
  p.rate_hz = s.rate_hz;
  p.still_start_s = s.still_start_s;
  p.poses = s.poses;
  p.hold_s = s.hold_s;
  p.move_s = s.move_s;
  p.shuffle_poses = true;
  p.record_truth = true;
  p.temp_start_c = s.temp_start_c;
  p.temp_tau_s = s.temp_tau_s;
  const double g0 = kStandardGravity;
  p.accel_noise_density = s.options.accel_noise_density / g0;  // output units: g
  p.accel_bias_walk = s.options.accel_random_walk / g0;
  p.gyro_noise_density = s.options.gyro_noise_density;
  p.gyro_bias_walk = s.sim_gyro_walk >= 0 ? s.sim_gyro_walk : s.options.gyro_random_walk;
  std::mt19937_64 rng(s.seed * 101 + 7);
  std::normal_distribution<double> nd;
  const double accel_prior = s.calibration_accel_bias_sigma > 0 ? s.calibration_accel_bias_sigma
                                                                : s.options.accel_bias_sigma;
  p.accel.bias = sim::draw3(nd, rng) * (accel_prior / g0);
  p.gyro.bias = sim::draw3(nd, rng) * s.options.gyro_bias_sigma;
  p.gyro.bias_temp = s.gyro_bias_temp;
  p.gyro.reference_temp_c = 35.0;
  return p;
}

inline TruthRun run_truth(const TruthSetup& s) {
  const sim::ProtocolOptions p = protocol_of(s);
  const sim::ProtocolRecording rec = sim::simulate_protocol(p);
  TruthRun run;
  run.calibration = identity_calibration();
  if (s.calibration_accel_bias_sigma > 0) {
    models::AccelModel::Params sigma = models::AccelModel::Params::Zero();
    sigma.head<3>().setConstant(s.calibration_accel_bias_sigma / kStandardGravity);  // [g]
    run.calibration.accelerometer->sigma = sigma;
  }
  run.truth_gyro_bias = p.gyro.bias;
  run.converged_s = s.still_start_s + 3 * (s.hold_s + s.move_s);
  track::TrackOptions told = s.options;
  told.gyro_noise_density *= s.filter_noise_scale;
  told.gyro_random_walk *= s.filter_noise_scale;
  told.accel_noise_density *= s.filter_noise_scale;
  told.accel_random_walk *= s.filter_noise_scale;
  track::Tracker tracker(run.calibration, told);
  const auto& log = rec.log;
  Eigen::Matrix3d R_align = Eigen::Matrix3d::Identity();
  auto truth_of = [&](std::size_t k) {
    Eigen::Matrix<double, 9, 1> t = Eigen::Matrix<double, 9, 1>::Zero();
    const double temp = log.has_temp() ? log.temp_c[k] : std::nan("");
    t.segment<3>(3) = p.gyro.bias_at(temp) + rec.truth_gyro_walk[k];
    t.segment<3>(6) = (p.accel.bias + rec.truth_accel_walk[k]) * kStandardGravity;
    return t;
  };
  for (std::size_t k = 0; k < log.size(); ++k) {
    tracker.add(log.t_s[k], log.accel_raw[k], log.gyro_raw[k],
                log.has_temp() ? log.temp_c[k] : kNoTemperature);
    const Eigen::Matrix3d R_true = rec.truth_q_w_b[k].toRotationMatrix();
    if (k == 0) {
      // The filter's world frame is the truth's turned about z: align the heading only.
      const Eigen::Matrix3d M = tracker.nominal().q_w_b.toRotationMatrix() * R_true.transpose();
      R_align = Eigen::AngleAxisd(std::atan2(M(1, 0), M(0, 0)), Eigen::Vector3d::UnitZ())
                    .toRotationMatrix();
    }
    if (k % s.check_every != 0 && k + 1 != log.size()) continue;
    TruthCheck c;
    c.t_s = log.t_s[k];
    const auto& x = tracker.nominal();
    const Eigen::Matrix<double, 9, 1> truth = truth_of(k);
    c.error.segment<3>(0) =
        log_so3(Eigen::Quaterniond(R_align * R_true * x.q_w_b.toRotationMatrix().transpose()));
    c.error.segment<3>(3) = truth.segment<3>(3) - x.gyro_bias;
    c.error.segment<3>(6) = truth.segment<3>(6) - x.accel_bias;
    c.P = tracker.covariance().topLeftCorner<9, 9>();
    run.checks.push_back(c);
  }
  run.final_truth = truth_of(log.size() - 1);
  run.result = tracker.result();
  run.final_P = tracker.covariance();
  return run;
}

}  // namespace plumb::test
