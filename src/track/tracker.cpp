#include "plumb/track/tracker.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/core/rotation.hpp"
#include "plumb/core/units.hpp"

namespace plumb::track {
namespace {

constexpr double kInitialTiltSigma = 0.2;  // [rad], before the first gravity update

// The calibration's own 1-sigma of its accelerometer bias, carried to the calibrated side
// (a = T·S·(raw − b): δa = −T·S·δb) in m/s²; none unless every axis's is positive and finite.
std::optional<Eigen::Vector3d> accel_bias_prior(const models::AccelBlock& block, double to_si) {
  if (!block.sigma) return std::nullopt;
  const Eigen::Vector3d sb = block.sigma->head<3>();
  if (!sb.allFinite() || !(sb.minCoeff() > 0)) return std::nullopt;
  const Eigen::Matrix3d A = block.model.matrix();
  const Eigen::Matrix3d C = A * sb.cwiseAbs2().asDiagonal() * A.transpose();
  const Eigen::Vector3d s = C.diagonal().cwiseSqrt() * to_si;
  if (!s.allFinite() || !(s.minCoeff() > 0)) return std::nullopt;
  return s;
}

}  // namespace

void TrackOptions::set_noise(const models::ImuNoiseModel& noise) {
  if (noise.gyro_noise_density) gyro_noise_density = *noise.gyro_noise_density;
  if (noise.gyro_random_walk) gyro_random_walk = *noise.gyro_random_walk;
  if (noise.accel_noise_density) accel_noise_density = *noise.accel_noise_density;
  if (noise.accel_random_walk) accel_random_walk = *noise.accel_random_walk;
}

bool TrackOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  for (double v : {gyro_noise_density, accel_noise_density, mag_noise})
    if (!positive(v)) return bad("white-noise figures must be positive");
  for (double v : {gyro_random_walk, accel_random_walk, mag_offset_walk})
    if (!(v >= 0 && std::isfinite(v))) return bad("random-walk figures must be >= 0");
  for (double v : {gyro_bias_sigma, accel_bias_sigma, mag_offset_sigma, yaw_sigma})
    if (!positive(v)) return bad("prior sigmas must be positive");
  if (!(block_s > 0 && block_s <= 10)) return bad("the block length must be in (0, 10] s");
  if (!positive(still_sigmas)) return bad("the still gate's sigmas must be positive");
  if (!(still_hold_s >= 0 && std::isfinite(still_hold_s)))
    return bad("the still hold must be >= 0 s");
  for (double v : {still_accel_sigma, still_gate_slack, motion_accel_sigma, zero_rate_sigma})
    if (!(v >= 0 && std::isfinite(v))) return bad("unmodelled-motion sigmas must be >= 0");
  if (!positive(innovation_gate)) return bad("the innovation gate must be positive");
  if (!(observed_fraction > 0 && observed_fraction < 1))
    return bad("the observed fraction must be in (0, 1)");
  return true;
}

void Tracker::LineSums::add(double t, const Eigen::Vector3d& b, const Eigen::Vector3d& sigma) {
  if (!std::isfinite(t)) return;
  if (n == 0) t_ref = t;
  ++n;
  const double u = t - t_ref;  // about the first, against cancellation
  for (int i = 0; i < 3; ++i) {
    if (!(sigma[i] > 0)) continue;
    const double w = 1.0;  // observed (sigma > 0): equal weights, see TemperatureLine
    sw[i] += w;
    st[i] += w * u;
    stt[i] += w * u * u;
    sb[i] += w * b[i];
    stb[i] += w * u * b[i];
    sbb[i] += w * b[i] * b[i];
  }
  tmin = std::min(tmin, t);
  tmax = std::max(tmax, t);
}

std::optional<TemperatureLine> Tracker::LineSums::line(double duration_s) const {
  if (!(tmax - tmin >= 1.0)) return std::nullopt;  // less than a kelvin: no slope to see
  TemperatureLine l;
  l.temp_span_c = tmax - tmin;
  double t0_sum = 0.0, w_sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (!(sw[i] > 0)) return std::nullopt;
    const double mt = st[i] / sw[i], mb = sb[i] / sw[i];
    const double vt = stt[i] / sw[i] - mt * mt;
    if (!(vt > 0)) return std::nullopt;
    const double cov = stb[i] / sw[i] - mt * mb;
    l.slope[i] = cov / vt;
    l.bias[i] = mb;  // at the axis's weighted mean temperature, moved to T₀ below
    // The estimates are one a block and strongly correlated; count one independent figure per
    // 10 s of log (docs/track.md), with the scatter about the line.
    const double resid = std::max(0.0, sbb[i] / sw[i] - mb * mb - cov * cov / vt);
    const double n_eff = std::max(2.0, duration_s / 10.0);
    l.slope_sigma[i] = std::sqrt(resid / (n_eff * vt));
    t0_sum += mt * sw[i];
    w_sum += sw[i];
    l.bias[i] -= l.slope[i] * mt;  // at u = 0 for now
  }
  const double u0 = t0_sum / w_sum;
  l.bias += l.slope * u0;
  l.reference_temp_c = t_ref + u0;
  return l;
}

Tracker::Tracker(const models::ImuCalibration& calibration, const TrackOptions& options)
    : calibration_(calibration), options_(options) {
  require_valid(options, "tracking options");
  if (!calibration.accelerometer || !calibration.gyroscope)
    throw InputError("tracking needs a calibration with an accelerometer and a gyroscope block");
  const auto& am = calibration.accelerometer->model;
  if (am.output_units == AccelUnits::kCounts)
    throw InputError("the calibration's accelerometer output is in counts, not g or m/s^2");
  if (calibration.gyroscope->model.output_units == GyroUnits::kCounts)
    throw InputError("the calibration's gyroscope output is in counts, not rad/s or deg/s");
  accel_to_si_ = accel_factor(am.output_units, AccelUnits::kMetersPerSecond2);
  gyro_to_si_ = gyro_factor(calibration.gyroscope->model.output_units, GyroUnits::kRadPerSecond);
  const auto& fit = calibration.accelerometer->fit;
  gravity_ = fit && fit->gravity > 0 && fit->units != AccelUnits::kCounts
                 ? fit->gravity * accel_factor(fit->units, AccelUnits::kMetersPerSecond2)
                 : kStandardGravity;
  has_mag_model_ = options.use_magnetometer && calibration.magnetometer &&
                   calibration.magnetometer->model.aligned_to_accelerometer;
  if (options.use_magnetometer && calibration.magnetometer && !has_mag_model_)
    result_.warnings.emplace_back(
        "the magnetometer is not aligned to the accelerometer: its readings are not used");
  prior_sigma_g_.setConstant(options.gyro_bias_sigma);
  prior_sigma_a_.setConstant(options.accel_bias_sigma);
  if (options.accel_bias_prior_from_calibration)
    prior_sigma_a_ =
        accel_bias_prior(*calibration.accelerometer, accel_to_si_).value_or(prior_sigma_a_);
}

void Tracker::start(const Eigen::Vector3d& accel) {
  // Tilt from gravity, heading arbitrary (0 about world z) until a magnetometer gives it.
  x_ = NominalState{};
  x_.q_w_b = Eigen::Quaterniond::FromTwoVectors(accel, Eigen::Vector3d::UnitZ()).normalized();
  P_.setZero();
  P_(0, 0) = P_(1, 1) = kInitialTiltSigma * kInitialTiltSigma;
  P_(2, 2) = options_.yaw_sigma * options_.yaw_sigma;
  P_.block<3, 3>(kGyroBias, kGyroBias).diagonal() = prior_sigma_g_.cwiseAbs2();
  P_.block<3, 3>(kAccelBias, kAccelBias).diagonal() = prior_sigma_a_.cwiseAbs2();
  started_ = true;
}

bool Tracker::add(double t_s, const Eigen::Vector3d& accel_raw, const Eigen::Vector3d& gyro_raw,
                  double temp_c) {
  const Eigen::Vector3d a =
      calibration_.accelerometer->model.apply(accel_raw, temp_c) * accel_to_si_;
  const Eigen::Vector3d w = calibration_.gyroscope->model.apply(gyro_raw, a, temp_c) * gyro_to_si_;
  if (!a.allFinite() || !w.allFinite() || !std::isfinite(t_s))
    throw InputError(fmt::format("sample at t = {} s: a reading is not a finite number", t_s));
  if (!started_) {
    start(a);
    block_t0_ = t_first_ = t_s;
  } else {
    const double h = t_s - t_last_;
    if (!(h > 0))
      throw InputError(
          fmt::format("sample at t = {} s: time does not increase (previous {} s)", t_s, t_last_));
    const Eigen::Vector3d w0 = w_last_ - x_.gyro_bias, w1 = w - x_.gyro_bias;
    const Eigen::Vector3d wm = 0.5 * (w0 + w1);
    x_.q_w_b = rk4_step(x_.q_w_b, w0, wm, w1, h);
    const Eigen::Matrix3d step = -theta_gyro_bias_jacobian(x_.q_w_b, wm, h);
    gamma_ += step;
    // The step's noise is half the last sample's and half this one's (the trapezoid).
    gamma_own_ += (block_n_ == 0 ? 0.5 : 1.0) / h * step;
    block_h_ += h;
    rate_hz_ = rate_hz_ > 0 ? 0.99 * rate_hz_ + 0.01 / h : 1.0 / h;
  }
  accel_w_sum_ += x_.q_w_b * a;
  gyro_sum_ += w;
  gyro_sq_ += w.squaredNorm();
  const double an = a.norm();
  accel_norm_sum_ += an;
  accel_norm_sq_ += an * an;
  temp_sum_ += temp_c;
  ++block_n_;
  t_last_ = t_s;
  w_last_ = w;
  ++result_.samples;
  if (t_s - block_t0_ >= options_.block_s - 0.5 * (rate_hz_ > 0 ? 1.0 / rate_hz_ : 0.0))
    end_block();
  return true;
}

void Tracker::add_mag(double t_s, const Eigen::Vector3d& mag_raw) {
  if (!has_mag_model_ || !started_) return;
  const Eigen::Vector3d m = calibration_.magnetometer->model.apply(mag_raw);
  if (!m.allFinite() || !std::isfinite(t_s)) return;
  mag_sum_ += x_.q_w_b * m;
  ++mag_n_;
}

void Tracker::propagate_covariance() {
  // F = I except F(δθ, δb_g) = −Γ: only the orientation's rows and columns change.
  P_.block<3, kStateSize>(kTheta, 0) -= gamma_ * P_.block<3, kStateSize>(kGyroBias, 0);
  P_.block<kStateSize, 3>(0, kTheta) -= P_.block<kStateSize, 3>(0, kGyroBias) * gamma_.transpose();
  const double h = block_h_;
  P_.block<3, 3>(kTheta, kTheta).diagonal().array() +=
      options_.gyro_noise_density * options_.gyro_noise_density * h;
  P_.block<3, 3>(kGyroBias, kGyroBias).diagonal().array() +=
      options_.gyro_random_walk * options_.gyro_random_walk * h;
  P_.block<3, 3>(kAccelBias, kAccelBias).diagonal().array() +=
      options_.accel_random_walk * options_.accel_random_walk * h;
  if (mag_started_) {
    const double s = options_.mag_offset_walk * x_.field_norm;
    P_.block<3, 3>(kMagOffset, kMagOffset).diagonal().array() += s * s * h;
    P_(kFieldNorm, kFieldNorm) += s * s * h;
    P_(kFieldDip, kFieldDip) += options_.mag_offset_walk * options_.mag_offset_walk * h;
  }
}

bool Tracker::still_gate() const {
  const double n = block_n_;
  if (block_n_ < 2 || rate_hz_ <= 0) return false;
  const double k = options_.still_sigmas;
  // Block means against their noise: the rate (bias removed) near zero, |a| near g, and the
  // scatter of both within the white noise's (a χ² bound).
  const Eigen::Vector3d w_mean = gyro_sum_ / n;
  const double sg2 = options_.gyro_noise_density * options_.gyro_noise_density * rate_hz_;
  const double sa2 = options_.accel_noise_density * options_.accel_noise_density * rate_hz_;
  const double pg = P_.block<3, 3>(kGyroBias, kGyroBias).trace() / 3.0;
  const double pa = P_.block<3, 3>(kAccelBias, kAccelBias).trace() / 3.0;
  if ((w_mean - x_.gyro_bias).norm() > k * std::sqrt(3.0 * (sg2 / n + pg))) return false;
  const double a_mean = accel_norm_sum_ / n;
  const double slack = options_.still_gate_slack;
  if (std::abs(a_mean - gravity_) > k * std::sqrt(sa2 / n + pa) + slack) return false;
  const double chi = 1.0 + k * std::sqrt(2.0 / (n - 1));
  const double var_a = std::max(0.0, accel_norm_sq_ - n * a_mean * a_mean) / (n - 1);
  const double var_w = std::max(0.0, gyro_sq_ - n * w_mean.squaredNorm()) / (n - 1);
  return var_a <= chi * (sa2 + slack * slack) && var_w <= chi * 3.0 * sg2;
}

void Tracker::update(const Eigen::Vector3d& residual, const Eigen::Matrix<double, 3, kStateSize>& H,
                     const Eigen::Matrix3d& R_in, bool robust, bool correlated) {
  // E[δx·yᵀ] of the innovation y = H·δx + v: P·Hᵀ, plus E[δx·vᵀ] when v is in δx already.
  Eigen::Matrix<double, kStateSize, 3> PHt = P_ * H.transpose();
  Eigen::Matrix3d HPHt = H * PHt;
  if (correlated) {
    const Eigen::Matrix3d HX = H * rate_noise_cross_;
    HPHt += HX + HX.transpose();
    PHt += rate_noise_cross_;
  }
  Eigen::Matrix3d R = R_in;
  Eigen::Matrix3d S = HPHt + R;
  const double d2 = residual.dot(S.ldlt().solve(residual));
  if (robust && d2 > options_.innovation_gate) {
    // Huber-like: the innovation's weight falls as 1/d² beyond the gate.
    R *= d2 / options_.innovation_gate;
    S = HPHt + R;
    ++result_.downweighted;
  }
  const Eigen::Matrix<double, kStateSize, 3> K = PHt * S.inverse();
  x_ = inject(x_, K * residual);
  P_ -= K * PHt.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  // δx⁺ = δx − K·y: its correlation with the block's gyro noise, used up by its own update.
  if (correlated)
    rate_noise_cross_.setZero();
  else
    rate_noise_cross_ -= K * (H * rate_noise_cross_);
}

void Tracker::start_mag(const Eigen::Vector3d& m_w_est) {
  // Heading: world x onto the field's horizontal part; norm and dip from the field seen.
  const double yaw = std::atan2(m_w_est.y(), m_w_est.x());
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()));
  x_.q_w_b = (turn * x_.q_w_b).normalized();
  // The heading turn rotates the orientation error's world axes: rotate its rows/columns.
  Eigen::Matrix<double, kStateSize, kStateSize> T = StateMatrix::Identity();
  T.block<3, 3>(kTheta, kTheta) = turn.toRotationMatrix();
  P_ = T * P_ * T.transpose();
  const Eigen::Vector3d m_w = turn * m_w_est;
  x_.field_norm = m_w.norm();
  x_.field_dip_rad = std::atan2(-m_w.z(), std::hypot(m_w.x(), m_w.y()));
  x_.mag_offset.setZero();
  const double s = options_.mag_offset_sigma * x_.field_norm;
  P_.block<3, 3>(kMagOffset, kMagOffset).diagonal().setConstant(s * s);
  P_(kFieldNorm, kFieldNorm) = s * s;
  P_(kFieldDip, kFieldDip) = options_.mag_offset_sigma * options_.mag_offset_sigma;
  // The heading is now known to the field's sigma over its horizontal part.
  const double sh =
      (options_.mag_noise + options_.mag_offset_sigma) / std::max(1e-3, std::cos(x_.field_dip_rad));
  for (int i = 0; i < kStateSize; ++i) P_(kTheta + 2, i) = P_(i, kTheta + 2) = 0.0;
  P_(kTheta + 2, kTheta + 2) = sh * sh;
  mag_started_ = true;
  result_.used_magnetometer = true;
}

void Tracker::update_mag() {
  const Eigen::Vector3d m_w_mean = mag_sum_ / mag_n_;
  if (!mag_started_) {
    start_mag(m_w_mean);
    return;
  }
  const Eigen::Vector3d z = x_.q_w_b.conjugate() * m_w_mean;
  Eigen::Matrix<double, 3, kStateSize> H;
  const Eigen::Vector3d pred = predict_mag(x_, &H);
  const double s = options_.mag_noise * x_.field_norm;
  update(z - pred, H, Eigen::Matrix3d::Identity() * (s * s / mag_n_), true);
}

void Tracker::end_block() {
  const double n = block_n_;
  if (block_h_ > 0) propagate_covariance();
  // Each sample i of the block stands for its interval h_i: noise of variance σ_g²/h_i that
  // enters δθ as −R̂·h_i·n_i, so E[δθ·vᵀ] = −Σ R̂·σ_g²/n for v the block's mean, one term a
  // sample whatever its interval. (Γ_own·σ_g²·rate/n, rate a running mean of 1/h, claims more
  // correlation than the variances allow once the intervals vary: mean(h)·mean(1/h) > 1.)
  const double rate = rate_hz_ > 0 ? rate_hz_ : 1.0 / options_.block_s;
  rate_noise_cross_.setZero();
  rate_noise_cross_.block<3, 3>(kTheta, 0) =
      -gamma_own_ * (options_.gyro_noise_density * options_.gyro_noise_density / n);
  still_ = still_gate();
  if (!still_)
    still_since_ = -1.0;
  else if (still_since_ < 0)
    still_since_ = block_t0_;
  const bool held = still_ && t_last_ - still_since_ >= options_.still_hold_s;
  // Gravity: the block's mean specific force, each sample rotated into the block's last frame.
  {
    const Eigen::Vector3d z = x_.q_w_b.conjugate() * (accel_w_sum_ / n);
    Eigen::Matrix<double, 3, kStateSize> H;
    const Eigen::Vector3d pred = predict_accel(x_, gravity_, &H);
    const double extra = still_ ? options_.still_accel_sigma : options_.motion_accel_sigma;
    const double r =
        options_.accel_noise_density * options_.accel_noise_density * rate / n + extra * extra;
    update(z - pred, H, Eigen::Matrix3d::Identity() * r, true);
  }
  if (held) {
    Eigen::Matrix<double, 3, kStateSize> H;
    const Eigen::Vector3d pred = predict_zero_rate(x_, &H);
    const double r = options_.gyro_noise_density * options_.gyro_noise_density * rate / n +
                     options_.zero_rate_sigma * options_.zero_rate_sigma;
    update(gyro_sum_ / n - pred, H, Eigen::Matrix3d::Identity() * r, true, true);
  }
  if (mag_n_ > 0) {
    update_mag();
    result_.mag_samples += static_cast<std::size_t>(mag_n_);
  }
  // Which components the data pinned down, and the temperature lines' sums.
  observed_ = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::sqrt(P_(kGyroBias + i, kGyroBias + i)) <
        options_.observed_fraction * prior_sigma_g_[i])
      observed_ |= 1u << i;
    if (std::sqrt(P_(kAccelBias + i, kAccelBias + i)) <
        options_.observed_fraction * prior_sigma_a_[i])
      observed_ |= 1u << (3 + i);
  }
  result_.observed_ever |= observed_;
  const double temp = temp_sum_ / n;
  if (std::isfinite(temp)) {
    const TrackState s = state();
    auto masked = [&](Eigen::Vector3d sigma, unsigned bits) {
      for (int i = 0; i < 3; ++i)
        if (!(bits & (1u << i))) sigma[i] = 0.0;  // unobserved: left out of the line
      return sigma;
    };
    gyro_line_.add(temp, s.gyro_bias, masked(s.gyro_bias_sigma, observed_ & kObservedGyro));
    accel_line_.add(temp, s.accel_bias, masked(s.accel_bias_sigma, observed_ >> 3));
  }
  ++result_.blocks;
  if (still_) ++result_.still_blocks;
  block_n_ = 0;
  block_h_ = 0.0;
  block_t0_ = t_last_;
  gamma_.setZero();
  gamma_own_.setZero();
  accel_w_sum_.setZero();
  gyro_sum_.setZero();
  mag_sum_.setZero();
  mag_n_ = 0;
  gyro_sq_ = accel_norm_sum_ = accel_norm_sq_ = temp_sum_ = 0.0;
}

TrackState Tracker::state() const {
  TrackState s;
  s.t_s = t_last_;
  s.q_w_b = x_.q_w_b;
  s.gyro_bias = x_.gyro_bias;
  s.accel_bias = x_.accel_bias;
  const StateVector sd = P_.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.gyro_bias_sigma = sd.segment<3>(kGyroBias);
  s.accel_bias_sigma = sd.segment<3>(kAccelBias);
  s.tilt_sigma_rad = sd.segment<3>(kTheta);
  if (mag_started_) {
    s.mag_offset = x_.mag_offset;
    s.field_norm = x_.field_norm;
    s.field_dip_deg = x_.field_dip_rad * kDegPerRad;
  }
  s.still = still_;
  s.observed = observed_;
  return s;
}

TrackResult Tracker::result() const {
  TrackResult r = result_;
  r.final_state = state();
  r.start_t_s = t_first_;
  const double duration = started_ ? t_last_ - t_first_ : 0.0;
  r.gyro_temperature = gyro_line_.line(duration);
  r.accel_temperature = accel_line_.line(duration);
  return r;
}

TrackResult track(const io::ImuLog& log, const models::ImuCalibration& calibration,
                  const TrackOptions& options) {
  if (!log.has_accel() || !log.has_gyro())
    throw InputError(log.source + ": tracking needs accelerometer and gyroscope readings");
  Tracker tracker(calibration, options);
  std::vector<TrackState> states;
  std::size_t j = 0;
  const bool temp = log.has_temp();
  for (std::size_t k = 0; k < log.size(); ++k) {
    for (; j < log.mag_raw.size() && j < log.mag_t_s.size() && log.mag_t_s[j] <= log.t_s[k]; ++j)
      tracker.add_mag(log.mag_t_s[j], log.mag_raw[j]);
    tracker.add(log.t_s[k], log.accel_raw[k], log.gyro_raw[k],
                temp ? log.temp_c[k] : kNoTemperature);
    if (options.every > 0 && k % options.every == 0) states.push_back(tracker.state());
  }
  TrackResult r = tracker.result();
  r.states = std::move(states);
  return r;
}

}  // namespace plumb::track
