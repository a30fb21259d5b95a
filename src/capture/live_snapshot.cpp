#include "plumb/capture/live_snapshot.hpp"

#include <cmath>

#include "plumb/calib/accel_fit.hpp"

namespace plumb::capture {
namespace {

// The 9-parameter live fit: up to this many poses it passes through them exactly, so its
// residual says nothing yet.
constexpr std::size_t kExactFitPoses = 9;

LivePose live_pose(const detect::StillPose& p, const Eigen::Vector3d& direction) {
  LivePose lp;
  lp.t_begin_s = p.t_begin_s;
  lp.t_end_s = p.t_end_s;
  lp.samples = p.samples();
  lp.direction = direction;
  lp.cell = coverage_cell_of(direction);
  lp.accel_sd = std::sqrt(std::max(0.0, p.accel_cov_raw.trace()) / 3.0);
  return lp;
}

void add_fit(RecorderState& st, const PoseProgress& s) {
  st.fit_poses = s.fit_poses();
  st.fit_min_poses = s.options().fit.min_poses;
  if (s.fit() && s.fit_ok()) {
    st.fit = s.fit_poses() <= kExactFitPoses ? LiveFitStatus::kExact : LiveFitStatus::kFitted;
    st.fit_rmse = s.fit()->rmse_after;
    const calib::AccelFitSummary& f = *s.fit();
    for (int k = 0; k < f.amplification.size(); ++k)
      st.amplification.push_back({std::string(calib::accel_param_name(k)), f.amplification[k]});
    st.worst_amplification = f.worst_amplification;
    st.weak_parameters = f.weak_parameters;
  } else if (!s.fit_message().empty()) {
    st.fit = LiveFitStatus::kFailed;
    st.fit_message = s.fit_message();
  }
}

}  // namespace

std::string_view to_string(LiveFitStatus s) {
  switch (s) {
    case LiveFitStatus::kNotRun:
      return "not run";
    case LiveFitStatus::kExact:
      return "exact";
    case LiveFitStatus::kFitted:
      return "fitted";
    case LiveFitStatus::kFailed:
      return "failed";
  }
  return "?";
}

RecorderState snapshot(const LiveSession& s) {
  RecorderState st;
  const LiveSessionOptions& o = s.options();
  st.state = s.state();
  st.recorded_s = s.elapsed_s();
  st.still_start_remaining_s = s.still_start_remaining_s();
  st.still_start_s = o.still_start_s;
  st.still_start_done = s.still_start_done();
  st.still_start_restarts = s.still_start_restarts();
  st.still_for_s = s.still_for_s();
  st.min_hold_s = o.min_hold_s;
  if (s.samples() > 0) {
    st.current_direction = s.current_direction();
    st.current_cell = coverage_cell_of(st.current_direction);
  }

  add_progress(st, s.progress(), s.has_gyro());
  st.completion = s.completion();
  return st;
}

void add_progress(RecorderState& st, const PoseProgress& p, bool has_gyro) {
  const LiveSessionOptions& o = p.options();
  st.poses = p.poses().size();
  st.min_poses = o.min_poses;
  st.pose_list.clear();
  for (std::size_t i = 0; i < p.poses().size() && i < p.directions().size(); ++i)
    st.pose_list.push_back(live_pose(p.poses()[i], p.directions()[i]));
  st.cell_counts = p.cell_counts();
  st.cells_covered = p.cells_covered();
  st.cells_needed = static_cast<int>(std::ceil(o.min_coverage * kCoverageCells - 1e-9));
  st.suggested_cell = p.suggested_cell();
  st.has_gyro = has_gyro;
  st.rotation_deg = p.rotation_deg();
  st.min_rotation_deg = o.min_rotation_deg;
  st.motions.clear();
  for (const PoseMotion& m : p.motions())
    st.motions.push_back({m.t_begin_s, m.t_end_s, m.axis, m.angle_deg});
  add_fit(st, p);
}

}  // namespace plumb::capture
