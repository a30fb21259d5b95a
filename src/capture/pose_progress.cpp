#include "plumb/capture/pose_progress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/units.hpp"

namespace plumb::capture {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

}  // namespace

PoseProgress::PoseProgress(LiveSessionOptions options) : options_(std::move(options)) {
  require_valid(options_, "live session options");
}

void PoseProgress::add(const detect::StillPose& pose) {
  poses_.push_back(pose);
  maybe_fit();
  refresh();
}

void PoseProgress::merge_into_last(const detect::StillPose& pose) {
  PLUMB_ENSURE(!poses_.empty(), "PoseProgress::merge_into_last: no pose yet");
  poses_.back() = pose;
  maybe_fit();
  refresh();
}

void PoseProgress::update_last(const detect::StillPose& pose) {
  PLUMB_ENSURE(!poses_.empty(), "PoseProgress::update_last: no pose yet");
  poses_.back() = pose;
}

int PoseProgress::cells_covered() const {
  return static_cast<int>(std::count_if(cells_.begin(), cells_.end(), [](int c) { return c > 0; }));
}

int PoseProgress::suggested_cell() const {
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

Eigen::Vector3d PoseProgress::direction_of(const Eigen::Vector3d& accel_raw) const {
  Eigen::Vector3d v = accel_raw;
  if (fit_) {
    v = fit_->model.apply(accel_raw, kNoTemperature);  // the live fit is the 9-parameter model
  } else if (center_) {
    v = accel_raw - *center_;
  }
  const double n = v.norm();
  return n > 0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}

void PoseProgress::maybe_fit() {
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

void PoseProgress::refresh() {
  dirs_.clear();
  cells_.fill(0);
  for (const auto& p : poses_) {
    dirs_.push_back(direction_of(p.accel_mean_raw));
    ++cells_[static_cast<std::size_t>(coverage_cell_of(dirs_.back()))];
  }
  motions_.clear();
  rotation_deg_.setZero();
  for (std::size_t i = 1; i < dirs_.size(); ++i) {
    PoseMotion m;
    m.from = i - 1;
    m.t_begin_s = poses_[i - 1].t_end_s;
    m.t_end_s = poses_[i].t_begin_s;
    const Eigen::Vector3d c = dirs_[i - 1].cross(dirs_[i]);
    const double s = c.norm();
    if (s >= 1e-12) {
      m.axis = c / s;
      m.angle_deg = angle_deg(dirs_[i - 1], dirs_[i]);
      rotation_deg_ += m.axis.cwiseAbs() * m.angle_deg;
    }
    motions_.push_back(m);
  }
}

std::vector<std::string> PoseProgress::missing(bool has_gyro) const {
  std::vector<std::string> out;
  if (poses_.size() < options_.min_poses)
    out.push_back(fmt::format("{} more poses ({} of {})", options_.min_poses - poses_.size(),
                              poses_.size(), options_.min_poses));
  const int need = static_cast<int>(std::ceil(options_.min_coverage * kCoverageCells - 1e-9));
  if (cells_covered() < need) {
    const int next = suggested_cell();
    out.push_back(fmt::format(
        "coverage {} of {} direction cells, need {}{}", cells_covered(), kCoverageCells, need,
        next >= 0 ? " (next: " + coverage_cell_name(next) + " up)" : std::string()));
  }
  if (has_gyro) {
    const char axes[] = {'x', 'y', 'z'};
    for (int i = 0; i < 3; ++i)
      if (rotation_deg_[i] < options_.min_rotation_deg)
        out.push_back(fmt::format("rotation about {} {:.0f} of {:.0f} deg", axes[i],
                                  rotation_deg_[i], options_.min_rotation_deg));
  }
  if (poses_.size() >= options_.fit.min_poses && !fit_ok_)
    out.push_back("an accelerometer fit the poses support: " + fit_message_);
  return out;
}

}  // namespace plumb::capture
