#include "plumb/view/replay.hpp"

#include <algorithm>
#include <cmath>

#include "plumb/capture/mag_cloud.hpp"
#include "plumb/capture/mag_ellipsoid.hpp"
#include "plumb/capture/pose_progress.hpp"
#include "plumb/core/error.hpp"

namespace plumb::view {
namespace {

// The still intervals of a detection in time order (the parts of its poses).
std::vector<detect::SampleRange> still_intervals(const detect::PoseDetection& d) {
  std::vector<detect::SampleRange> out;
  for (const auto& p : d.poses) out.insert(out.end(), p.parts.begin(), p.parts.end());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.begin < b.begin; });
  return out;
}

// The hold at sample `i` (log time t, from 0): the still start counting down, inside a still
// interval, or moving.
class HoldAt {
 public:
  HoldAt(const io::ImuLog& log, const Replay& r, const ReplayOptions& o)
      : log_(log),
        has_start_(r.detection_error.empty() &&
                   r.detection.still_start.rule == detect::StillRule::kStillStart),
        intervals_(still_intervals(r.detection)) {
    const auto& d = o.detection.detector;
    min_hold_s_ = r.detection_error.empty() &&
                          r.detection.still_start.rule == detect::StillRule::kQuietestWindows
                      ? d.short_min_pose_s
                      : d.min_pose_s;
    if (has_start_) start_ = r.detection.still_start.range;
  }

  void fill(capture::RecorderState& st, std::size_t i) {
    st.min_hold_s = min_hold_s_;
    st.still_start_done = true;
    if (has_start_) {
      const double b = log_.t_s[start_.begin], e = log_.t_s[start_.end - 1];
      st.still_start_s = e - b;
      if (i < start_.end - 1) {
        st.still_start_done = false;
        st.still_start_remaining_s = std::min(st.still_start_s, e - log_.t_s[i]);
        if (i >= start_.begin) {
          st.state = capture::LiveState::kStillStart;
          st.still_for_s = log_.t_s[i] - b;
          return;
        }
        st.state = capture::LiveState::kMoving;
        return;
      }
    }
    while (next_ < intervals_.size() && intervals_[next_].end <= i) ++next_;
    if (next_ < intervals_.size() && intervals_[next_].begin <= i) {
      st.state = capture::LiveState::kStill;
      st.still_for_s = log_.t_s[i] - log_.t_s[intervals_[next_].begin];
    } else {
      st.state = capture::LiveState::kMoving;
    }
  }

 private:
  const io::ImuLog& log_;
  bool has_start_;
  detect::SampleRange start_;
  std::vector<detect::SampleRange> intervals_;
  std::size_t next_ = 0;  // the first interval not ended before the sample asked (asked in order)
  double min_hold_s_ = 0.0;
};

}  // namespace

std::size_t Replay::index_at(double t) const {
  if (t_s.empty()) return 0;
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  return it == t_s.begin() ? 0 : static_cast<std::size_t>(it - t_s.begin()) - 1;
}

double replay_span_s(const io::ImuLog& log) {
  const std::vector<double>& t = log.has_accel() ? log.t_s : log.mag_t_s;
  return t.empty() ? 0.0 : t.back() - t.front();
}

double replay_step(double span_s, std::size_t max_states, double finest_s) {
  return std::max(finest_s, span_s / static_cast<double>(std::max<std::size_t>(1, max_states)));
}

Replay replay(const io::ImuLog& log, const ReplayOptions& options, double step_s,
              const std::string& source) {
  if (!(step_s > 0)) throw InputError("replay: the step must be positive");
  Replay r;
  r.step_s = step_s;
  // A magnetometer-only log runs on the magnetometer's times, with no poses to find.
  const bool accel = log.has_accel();
  const std::vector<double>& times = accel ? log.t_s : log.mag_t_s;
  const std::size_t n = times.size();
  if (n == 0) throw InputError(log.source + ": no samples to replay");
  if (!accel) {
    r.detection_error = "no accelerometer columns, so no poses";
  } else {
    try {
      r.detection = detect::detect_poses(log, options.detection);
    } catch (const DataError& e) {
      r.detection_error = e.what();
    }
  }
  const double t0 = times.front();
  r.end_s = times.back() - t0;
  capture::PoseProgress progress(options.protocol);
  std::size_t next_pose = 0;
  HoldAt hold(log, r, options);
  // The magnetometer has its own times: its readings up to each state's time join the cloud.
  capture::MagCloud mag;
  capture::MagEllipsoidTracker ellipsoid;
  std::size_t next_mag = 0;
  auto keep = [&](double t, std::size_t i, bool last) {
    const auto& poses = r.detection.poses;
    for (; next_pose < poses.size() && poses[next_pose].t_end_s - t0 <= t; ++next_pose)
      progress.add(poses[next_pose]);
    for (; next_mag < log.mag_raw.size() && log.mag_t_s[next_mag] - t0 <= t; ++next_mag)
      mag.add(log.mag_raw[next_mag]);
    ellipsoid.update(mag, last);
    capture::RecorderState st;
    st.source = source;
    st.samples = i + 1;
    st.layout_known = true;
    st.recorded_s = t;
    st.still_start_done = !accel;  // no still start to ask for without an accelerometer
    if (accel) {
      hold.fill(st, i);
      st.current_direction = progress.direction_of(log.accel_raw[i]);
      st.current_cell = capture::coverage_cell_of(st.current_direction);
    }
    capture::add_progress(st, progress, log.has_gyro());
    if (!r.detection_error.empty())
      st.completion.missing.push_back("poses: " + r.detection_error);
    else if (!st.still_start_done)
      st.completion.missing.push_back("the still start");
    for (std::string& m : progress.missing(log.has_gyro()))
      st.completion.missing.push_back(std::move(m));
    st.completion.complete = st.completion.missing.empty();
    st.mag_points = mag.points();
    st.mag_samples = mag.seen();
    st.mag_ellipsoid = ellipsoid.ellipsoid();
    st.mag_fit_message = ellipsoid.message();
    r.t_s.push_back(t);
    r.states.push_back(std::move(st));
  };
  double next = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = times[i] - t0;
    if (t >= next) {
      keep(t, i, i + 1 == n);
      next = (std::floor(t / step_s) + 1) * step_s;
    }
  }
  if (r.t_s.back() < r.end_s) keep(r.end_s, n - 1, true);
  return r;
}

}  // namespace plumb::view
