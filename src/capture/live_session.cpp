#include "plumb/capture/live_session.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "plumb/calib/accel_fit.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/detect/still_level.hpp"

namespace plumb::capture {
namespace {

// Windowed variances of noise-free (quantised, constant) data are 0; the accelerometer's
// threshold never goes below this fraction of |a|^2 so a steady reading is still still.
constexpr double kAccelVarianceFloor = 1e-10;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

}  // namespace

std::string_view to_string(LiveState s) {
  switch (s) {
    case LiveState::kWaiting:
      return "waiting for data";
    case LiveState::kStillStart:
      return "still start";
    case LiveState::kStill:
      return "hold still";
    case LiveState::kMoving:
      return "moving";
  }
  return "?";
}

void LiveSession::Accum::add(const Sample& s, std::size_t index) {
  if (n == 0) {
    t0 = s.t;
    i0 = index;
  }
  t1 = s.t;
  i1 = index;
  ++n;
  const Eigen::Vector3d d = s.a - mean;
  mean += d / static_cast<double>(n);
  m2 += d * (s.a - mean).transpose();
  gmean += (s.g - gmean) / static_cast<double>(n);
}

void LiveSession::Accum::merge(const Accum& o) {
  if (o.n == 0) return;
  if (n == 0) {
    *this = o;
    return;
  }
  const double na = static_cast<double>(n), nb = static_cast<double>(o.n), nt = na + nb;
  const Eigen::Vector3d d = o.mean - mean;
  mean += d * (nb / nt);
  m2 += o.m2 + d * d.transpose() * (na * nb / nt);
  gmean = (gmean * na + o.gmean * nb) / nt;
  t0 = std::min(t0, o.t0);
  t1 = std::max(t1, o.t1);
  i0 = std::min(i0, o.i0);
  i1 = std::max(i1, o.i1);
  n += o.n;
}

LiveSession::LiveSession(LiveSessionOptions options)
    : options_(std::move(options)), progress_(options_) {
  require_valid(options_, "live session options");
}

double LiveSession::still_start_remaining_s() const {
  if (still_start_done_) return 0.0;
  if (samples_ == 0) return options_.still_start_s;
  return std::max(0.0, options_.still_start_s - (t_last_ - ss_begin_t_));
}

double LiveSession::still_for_s() const {
  if (state_ == LiveState::kStillStart) return t_last_ - ss_begin_t_;
  if (state_ != LiveState::kStill || hold_.n == 0) return 0.0;
  return hold_.t1 - hold_.t0;
}

Eigen::Vector3d LiveSession::current_direction() const {
  if (samples_ == 0) return Eigen::Vector3d::Zero();
  return progress_.direction_of(last_accel_);
}

void LiveSession::window_variance(double& acc, double& gyr) const {
  const double n = static_cast<double>(window_.size());
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
  for (const auto& s : window_) {
    ma += s.a;
    mg += s.g;
  }
  ma /= n;
  mg /= n;
  Eigen::Vector3d va = Eigen::Vector3d::Zero(), vg = Eigen::Vector3d::Zero();
  for (const auto& s : window_) {
    va += (s.a - ma).cwiseAbs2();
    vg += (s.g - mg).cwiseAbs2();
  }
  acc = va.norm() / std::max(1.0, n - 1);
  gyr = has_gyro_ ? vg.norm() / std::max(1.0, n - 1) : 0.0;
}

void LiveSession::start_still_start(const Sample& s, std::size_t index, double va, double vg) {
  // The countdown restarts now, with the window's variance as the quietest seen.
  hold_ = Accum();
  hold_.add(s, index);
  ss_begin_t_ = s.t;
  ss_acc_var_.assign(1, va);
  ss_gyr_var_.assign(1, vg);
  quietest_acc_ = ss_max_acc_ = va;
  quietest_gyr_ = ss_max_gyr_ = vg;
}

detect::StillPose LiveSession::pose_of(const Accum& a) const {
  detect::StillPose p;
  p.range = {a.i0, a.i1 + 1};
  p.parts = {p.range};
  p.sample_count = a.n;
  p.t_begin_s = a.t0;
  p.t_end_s = a.t1;
  p.accel_mean_raw = a.mean;
  p.accel_cov_raw = a.m2 / std::max(1.0, static_cast<double>(a.n) - 1.0);
  p.gyro_mean_raw = a.gmean;
  p.temp_mean_c = std::nan("");
  return p;
}

void LiveSession::commit_hold() {
  hold_is_pose_ = true;
  hold_merged_ = false;
  if (!accums_.empty() && options_.merge_angle_deg > 0 &&
      angle_deg(progress_.direction_of(accums_.back().mean), progress_.direction_of(hold_.mean)) <
          options_.merge_angle_deg) {
    hold_merged_ = true;
    merged_base_ = accums_.back();
    Accum m = merged_base_;
    m.merge(hold_);
    accums_.back() = m;
    progress_.merge_into_last(pose_of(m));
  } else {
    accums_.push_back(hold_);
    progress_.add(pose_of(hold_));
  }
}

void LiveSession::add(double t_s, const Eigen::Vector3d& accel_raw,
                      const Eigen::Vector3d* gyro_raw) {
  if (!std::isfinite(t_s) || !accel_raw.allFinite()) return;
  if (samples_ > 0 && !(t_s > t_last_)) return;
  const bool gyro_ok = gyro_raw != nullptr && gyro_raw->allFinite();
  if (samples_ == 0) {
    t_first_ = t_s;
    has_gyro_ = gyro_ok;
    state_ = LiveState::kStillStart;
    ss_begin_t_ = t_s;
  }
  const Sample s{t_s, accel_raw, has_gyro_ && gyro_ok ? *gyro_raw : Eigen::Vector3d::Zero()};
  const std::size_t index = samples_++;
  t_last_ = t_s;
  last_accel_ = accel_raw;
  window_.push_back(s);
  while (window_.size() > 2 && window_.front().t < t_s - options_.window_s) window_.pop_front();
  const bool window_full = t_s - window_.front().t >= 0.8 * options_.window_s;
  const double floor = kAccelVarianceFloor * accel_raw.squaredNorm();

  if (!still_start_done_)
    add_to_still_start(s, index, window_full, floor);
  else
    add_after_still_start(s, index, floor);
}

// The still start counting down: every window must be within still_factor of the quietest
// seen, else the countdown restarts; once it has lasted still_start_s it sets the still level.
void LiveSession::add_to_still_start(const Sample& s, std::size_t index, bool window_full,
                                     double floor) {
  if (!window_full) {
    hold_.add(s, index);
    return;
  }
  double va, vg;
  window_variance(va, vg);
  if (ss_acc_var_.empty()) {  // the first full window: the countdown keeps its start
    ss_acc_var_.assign(1, va);
    ss_gyr_var_.assign(1, vg);
    quietest_acc_ = ss_max_acc_ = va;
    quietest_gyr_ = ss_max_gyr_ = vg;
    hold_.add(s, index);
    return;
  }
  quietest_acc_ = std::min(quietest_acc_, va);
  quietest_gyr_ = std::min(quietest_gyr_, vg);
  ss_max_acc_ = std::max(ss_max_acc_, va);
  ss_max_gyr_ = std::max(ss_max_gyr_, vg);
  ss_acc_var_.push_back(va);
  ss_gyr_var_.push_back(vg);
  const double f = options_.still_factor;
  const bool loud = !detect::within_still_level(ss_max_acc_, quietest_acc_, f, floor) ||
                    (has_gyro_ && quietest_gyr_ > 0 &&
                     !detect::within_still_level(ss_max_gyr_, quietest_gyr_, f));
  if (loud) {
    ++restarts_;
    start_still_start(s, index, va, vg);
    return;
  }
  hold_.add(s, index);
  if (s.t - ss_begin_t_ < options_.still_start_s) return;
  // Done: the still start's noise sets the thresholds, and it is the first pose.
  noise_acc_ = detect::still_level(ss_acc_var_, floor);
  noise_gyr_ = has_gyro_ ? detect::still_level(ss_gyr_var_, 0.0) : 0.0;
  still_start_done_ = true;
  state_ = LiveState::kStill;
  holding_ = true;
  accums_.push_back(hold_);
  progress_.add(pose_of(hold_));
  hold_is_pose_ = true;
  hold_merged_ = false;
}

// After the still start: still or moving against its level, and holds becoming poses.
void LiveSession::add_after_still_start(const Sample& s, std::size_t index, double floor) {
  double va, vg;
  window_variance(va, vg);
  const double f = options_.still_factor;
  const bool still =
      detect::within_still_level(va, noise_acc_, f, floor) &&
      (!has_gyro_ || noise_gyr_ <= 0 || detect::within_still_level(vg, noise_gyr_, f));
  if (!still) {
    if (hold_is_pose_) progress_.update_last(pose_of(accums_.back()));  // as held to the end
    state_ = LiveState::kMoving;
    holding_ = false;
    hold_is_pose_ = false;
    hold_merged_ = false;
    hold_ = Accum();
    return;
  }
  state_ = LiveState::kStill;
  if (!holding_) {
    holding_ = true;
    hold_ = Accum();
  }
  hold_.add(s, index);
  if (!hold_is_pose_) {
    if (hold_.t1 - hold_.t0 >= options_.min_hold_s) commit_hold();
    return;
  }
  // A pose being held longer: its statistics grow (directions are refreshed per pose, not
  // per sample; the mean barely moves while still).
  if (hold_merged_) {
    Accum m = merged_base_;
    m.merge(hold_);
    accums_.back() = m;
  } else {
    accums_.back() = hold_;
  }
  if (hold_.n % 32 == 0) progress_.update_last(pose_of(accums_.back()));
}

Completion LiveSession::completion() const {
  Completion c;
  if (!still_start_done_)
    c.missing.push_back(
        fmt::format("the still start (keep still {:.1f} s more)", still_start_remaining_s()));
  for (std::string& m : progress_.missing(has_gyro_)) c.missing.push_back(std::move(m));
  c.complete = c.missing.empty();
  return c;
}

}  // namespace plumb::capture
