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

bool LiveSessionOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (!(still_start_s > 0)) return bad("still_start_s must be positive");
  if (!(window_s > 0)) return bad("window_s must be positive");
  if (!(still_factor > 1)) return bad("still_factor must exceed 1");
  if (!(min_hold_s > window_s / 2)) return bad("min_hold_s must exceed half the window");
  if (!(merge_angle_deg >= 0)) return bad("merge_angle_deg must not be negative");
  if (min_poses < 1) return bad("min_poses must be at least 1");
  if (!(min_coverage >= 0 && min_coverage <= 1)) return bad("min_coverage must be in [0, 1]");
  if (!(min_rotation_deg >= 0)) return bad("min_rotation_deg must not be negative");
  if (fit_every < 1) return bad("fit_every must be at least 1");
  return fit.IsValid(error);
}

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

const std::array<Eigen::Vector3d, kCoverageCells>& coverage_directions() {
  static const std::array<Eigen::Vector3d, kCoverageCells> kDirs = [] {
    std::array<Eigen::Vector3d, kCoverageCells> d;
    // Azimuth order from +x counter-clockwise: +X, +X+Y, +Y, -X+Y, -X, -X-Y, -Y, +X-Y.
    const int ring[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    int k = 0;
    d[k++] = Eigen::Vector3d::UnitZ();
    for (int z : {1, 0, -1})
      for (const auto& xy : ring) d[k++] = Eigen::Vector3d(xy[0], xy[1], z).normalized();
    d[k++] = -Eigen::Vector3d::UnitZ();
    return d;
  }();
  return kDirs;
}

std::string coverage_cell_name(int cell) {
  PLUMB_ENSURE(cell >= 0 && cell < kCoverageCells, "coverage_cell_name: no such cell");
  const Eigen::Vector3d& d = coverage_directions()[static_cast<std::size_t>(cell)];
  std::string out;
  const char axes[] = {'X', 'Y', 'Z'};
  for (int i = 0; i < 3; ++i)
    if (std::abs(d[i]) > 0.1) out += fmt::format("{}{}", d[i] > 0 ? '+' : '-', axes[i]);
  return out;
}

int coverage_cell_of(const Eigen::Vector3d& direction) {
  int best = 0;
  double best_dot = -2;
  const auto& dirs = coverage_directions();
  for (int i = 0; i < kCoverageCells; ++i) {
    const double d = dirs[static_cast<std::size_t>(i)].dot(direction);
    if (d > best_dot) {
      best_dot = d;
      best = i;
    }
  }
  return best;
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

LiveSession::LiveSession(LiveSessionOptions options) : options_(std::move(options)) {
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
  return direction_of(last_accel_);
}

int LiveSession::cells_covered() const {
  return static_cast<int>(std::count_if(cells_.begin(), cells_.end(), [](int c) { return c > 0; }));
}

int LiveSession::suggested_cell() const {
  const auto& dirs = coverage_directions();
  int best = -1;
  double best_score = -1;
  for (int i = 0; i < kCoverageCells; ++i) {
    if (cells_[static_cast<std::size_t>(i)] > 0) continue;
    double nearest = 180.0;
    for (const auto& d : dirs_)
      nearest = std::min(nearest, angle_deg(d, dirs[static_cast<std::size_t>(i)]));
    // The six axis cells first: the fit needs every axis up and down.
    const bool axis = i == 0 || i == kCoverageCells - 1 || (i >= 9 && i <= 16 && i % 2 == 1);
    const double score = nearest + (axis ? 360.0 : 0.0);
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  return best;
}

Eigen::Vector3d LiveSession::direction_of(const Eigen::Vector3d& accel_raw) const {
  Eigen::Vector3d v = accel_raw;
  if (fit_) {
    v = fit_->model.apply(accel_raw, kNoTemperature);  // the live fit is the 9-parameter model
  } else if (center_) {
    v = accel_raw - *center_;
  }
  const double n = v.norm();
  return n > 0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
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
      angle_deg(direction_of(accums_.back().mean), direction_of(hold_.mean)) <
          options_.merge_angle_deg) {
    hold_merged_ = true;
    merged_base_ = accums_.back();
    Accum m = merged_base_;
    m.merge(hold_);
    accums_.back() = m;
    poses_.back() = pose_of(m);
  } else {
    accums_.push_back(hold_);
    poses_.push_back(pose_of(hold_));
  }
  maybe_fit();
  refresh();
}

void LiveSession::maybe_fit() {
  const std::size_t n = poses_.size();
  if (!fit_ && n >= 5) {
    // Before the fit can run, a sphere through the pose means finds the centre of raw counts
    // logged with an offset; it is trusted only when the means lie on it.
    std::vector<Eigen::Vector3d> means;
    for (const auto& p : poses_) means.push_back(p.accel_mean_raw);
    if (auto s = fit_sphere(means)) {
      const double r = 1.0 / std::sqrt(s->shape(0, 0));
      double ss = 0;
      for (const auto& m : means) ss += std::pow((m - s->center).norm() - r, 2);
      if (std::isfinite(r) && std::sqrt(ss / static_cast<double>(n)) < 0.03 * r)
        center_ = s->center;
    }
  }
  if (n < options_.fit.min_poses) return;
  if (fit_poses_ != 0 && n < fit_poses_ + options_.fit_every) return;
  fit_poses_ = n;
  try {
    fit_ = calib::fit_accel(poses_, options_.fit);
    fit_ok_ = true;
    fit_message_ = calib::describe(*fit_);
  } catch (const DataError& e) {
    fit_ok_ = false;
    fit_message_ = e.what();
  }
}

void LiveSession::refresh() {
  dirs_.clear();
  cells_.fill(0);
  for (const auto& p : poses_) {
    dirs_.push_back(direction_of(p.accel_mean_raw));
    ++cells_[static_cast<std::size_t>(coverage_cell_of(dirs_.back()))];
  }
  rotation_deg_.setZero();
  for (std::size_t i = 1; i < dirs_.size(); ++i) {
    const Eigen::Vector3d c = dirs_[i - 1].cross(dirs_[i]);
    const double s = c.norm();
    if (s < 1e-12) continue;
    rotation_deg_ += c.cwiseAbs() / s * angle_deg(dirs_[i - 1], dirs_[i]);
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
  poses_.push_back(pose_of(hold_));
  hold_is_pose_ = true;
  hold_merged_ = false;
  maybe_fit();
  refresh();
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
    if (hold_is_pose_) poses_.back() = pose_of(accums_.back());  // the pose as held to the end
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
  if (hold_.n % 32 == 0) poses_.back() = pose_of(accums_.back());
}

Completion LiveSession::completion() const {
  Completion c;
  if (!still_start_done_)
    c.missing.push_back(
        fmt::format("the still start (keep still {:.1f} s more)", still_start_remaining_s()));
  if (poses_.size() < options_.min_poses)
    c.missing.push_back(fmt::format("{} more poses ({} of {})", options_.min_poses - poses_.size(),
                                    poses_.size(), options_.min_poses));
  const int need = static_cast<int>(std::ceil(options_.min_coverage * kCoverageCells - 1e-9));
  if (cells_covered() < need) {
    const int next = suggested_cell();
    c.missing.push_back(fmt::format(
        "coverage {} of {} direction cells, need {}{}", cells_covered(), kCoverageCells, need,
        next >= 0 ? " (next: " + coverage_cell_name(next) + " up)" : std::string()));
  }
  if (has_gyro_) {
    const char axes[] = {'x', 'y', 'z'};
    for (int i = 0; i < 3; ++i)
      if (rotation_deg_[i] < options_.min_rotation_deg)
        c.missing.push_back(fmt::format("rotation about {} {:.0f} of {:.0f} deg", axes[i],
                                        rotation_deg_[i], options_.min_rotation_deg));
  }
  if (poses_.size() >= options_.fit.min_poses && !fit_ok_)
    c.missing.push_back("an accelerometer fit the poses support: " + fit_message_);
  c.complete = c.missing.empty();
  return c;
}

}  // namespace plumb::capture
