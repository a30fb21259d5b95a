#include "plumb/view/state_json.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "plumb/formats/json_writer.hpp"

namespace plumb::view {
namespace {

namespace json = formats::json;
using json::num;
using json::str;
using json::vec;

std::string boolean(bool b) { return b ? "true" : "false"; }
std::string integer(long long v) { return std::to_string(v); }

// A JSON array of already-rendered values on one line.
std::string array(const std::vector<std::string>& items) {
  std::string s = "[";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s + "]";
}

std::string stream_json(const capture::RecorderState& s) {
  json::Object o(4);
  o.add("source", str(s.source)).add("output", str(s.output)).add("wall_s", num(s.wall_s));
  o.add("lines_saved", integer(static_cast<long long>(s.lines_saved)));
  o.add("bad_lines", integer(static_cast<long long>(s.bad_lines)));
  o.add("first_bad_message", str(s.first_bad_message));
  o.add("samples", integer(static_cast<long long>(s.samples)));
  o.add("layout_known", boolean(s.layout_known));
  return o.text();
}

std::string hold_json(const capture::RecorderState& s) {
  json::Object o(4);
  o.add("state", str(capture::to_string(s.state)));
  o.add("still_start_done", boolean(s.still_start_done));
  o.add("still_start_s", num(s.still_start_s));
  o.add("still_start_remaining_s", num(s.still_start_remaining_s));
  o.add("still_start_restarts", integer(s.still_start_restarts));
  o.add("still_for_s", num(s.still_for_s)).add("min_hold_s", num(s.min_hold_s));
  return o.text();
}

std::string cells_json(const capture::RecorderState& s) {
  std::vector<std::string> cells;
  for (int c = 0; c < capture::kCoverageCells; ++c) {
    json::Object o(0);
    o.add("name", str(capture::coverage_cell_name(c)));
    o.add("direction", vec(capture::coverage_directions()[static_cast<std::size_t>(c)]));
    o.add("poses", integer(s.cell_counts[static_cast<std::size_t>(c)]));
    std::string t = o.text();
    t.erase(std::remove(t.begin(), t.end(), '\n'), t.end());
    cells.push_back(t);
  }
  return array(cells);
}

std::string poses_json(const capture::RecorderState& s) {
  std::vector<std::string> poses;
  for (const capture::LivePose& p : s.pose_list)
    poses.push_back(fmt::format(
        "{{\"t_begin_s\": {}, \"t_end_s\": {}, \"samples\": {}, \"direction\": {}, \"cell\": {}, "
        "\"accel_sd\": {}}}",
        num(p.t_begin_s), num(p.t_end_s), p.samples, vec(p.direction), p.cell, num(p.accel_sd)));
  return array(poses);
}

std::string coverage_json(const capture::RecorderState& s) {
  json::Object o(4);
  o.add("poses", integer(static_cast<long long>(s.poses)));
  o.add("min_poses", integer(static_cast<long long>(s.min_poses)));
  o.add("cells_covered", integer(s.cells_covered)).add("cells_needed", integer(s.cells_needed));
  o.add("current_cell", integer(s.current_cell));
  o.add("current_direction", vec(s.current_direction));
  o.add("suggested_cell", integer(s.suggested_cell));
  o.add("suggested_name",
        s.suggested_cell >= 0 ? str(capture::coverage_cell_name(s.suggested_cell)) : "null");
  o.add("cells", cells_json(s));
  o.add("pose_list", poses_json(s));
  return o.text();
}

std::string rotation_json(const capture::RecorderState& s) {
  json::Object o(4);
  o.add("has_gyro", boolean(s.has_gyro)).add("deg", vec(s.rotation_deg));
  o.add("min_deg", num(s.min_rotation_deg));
  o.add("motions", integer(static_cast<long long>(s.motions.size())));
  std::vector<std::string> motions;
  for (const capture::LiveMotion& m : s.motions)
    motions.push_back(
        fmt::format("{{\"t_begin_s\": {}, \"t_end_s\": {}, \"axis\": {}, \"angle_deg\": {}}}",
                    num(m.t_begin_s), num(m.t_end_s), vec(m.axis), num(m.angle_deg)));
  o.add("motion_list", array(motions));
  return o.text();
}

std::string fit_json(const capture::RecorderState& s) {
  json::Object o(4);
  o.add("status", str(capture::to_string(s.fit)));
  o.add("rmse_g", s.fit == capture::LiveFitStatus::kFitted ? num(s.fit_rmse) : "null");
  o.add("poses", integer(static_cast<long long>(s.fit_poses)));
  o.add("min_poses", integer(static_cast<long long>(s.fit_min_poses)));
  o.add("message", str(s.fit_message));
  std::vector<std::string> amp;
  for (const auto& a : s.amplification)
    amp.push_back(fmt::format("{{\"name\": {}, \"value\": {}}}", str(a.name), num(a.value)));
  o.add("amplification", array(amp));
  o.add("worst_amplification", num(s.worst_amplification));
  o.add("weak_parameters", json::strings(s.weak_parameters));
  return o.text();
}

std::string completion_json(const capture::Completion& c) {
  json::Object o(4);
  o.add("complete", boolean(c.complete)).add("missing", json::strings(c.missing));
  return o.text();
}

std::string accel_json(const models::AccelBlock& b) {
  json::Object o(6);
  o.add("bias", vec(b.model.bias)).add("scale", vec(b.model.scale));
  o.add("nonorthogonality", vec(b.model.nonorthogonality));
  o.add("input_units", str(to_string(b.model.input_units)));
  if (b.fit) {
    o.add("poses", integer(static_cast<long long>(b.fit->poses)));
    o.add("rmse_before", num(b.fit->rmse_before)).add("rmse_after", num(b.fit->rmse_after));
    o.add("units", str(to_string(b.fit->units)));
  }
  return o.text();
}

std::string gyro_json(const models::GyroBlock& b) {
  json::Object o(6);
  o.add("bias", vec(b.model.bias)).add("matrix", json::mat(b.model.matrix));
  if (b.fit) {
    o.add("motions", integer(static_cast<long long>(b.fit->motions)));
    o.add("residual_before_deg", num(b.fit->residual_before_deg));
    o.add("residual_after_deg", num(b.fit->residual_after_deg));
  }
  return o.text();
}

std::string mag_json(const models::MagBlock& b) {
  json::Object o(6);
  o.add("offset", vec(b.model.offset)).add("matrix", json::mat(b.model.matrix));
  if (b.fit)
    o.add("rmse_before_percent", num(b.fit->rmse_before))
        .add("rmse_after_percent", num(b.fit->rmse_after));
  return o.text();
}

std::string calibration_json(const ViewState& v) {
  json::Object o(4);
  o.add("path", str(v.calibration_path));
  const models::ImuCalibration& c = *v.calibration;
  o.add("accelerometer", c.accelerometer ? accel_json(*c.accelerometer) : "null");
  o.add("gyroscope", c.gyroscope ? gyro_json(*c.gyroscope) : "null");
  o.add("magnetometer", c.magnetometer ? mag_json(*c.magnetometer) : "null");
  return o.text();
}

std::string ellipsoid_json(const capture::MagEllipsoid& e) {
  json::Object o(6);
  o.add("center", vec(e.center)).add("center_sigma", vec(e.center_sigma));
  o.add("radii", vec(e.radii));
  o.add("axes", array({vec(e.axes.col(0)), vec(e.axes.col(1)), vec(e.axes.col(2))}));
  o.add("shape", json::mat(e.shape)).add("matrix", json::mat(e.matrix));
  o.add("rmse_percent", num(e.rmse_percent));
  o.add("points", integer(static_cast<long long>(e.points)));
  std::vector<std::string> outlines;
  for (const auto& outline : e.outlines) {
    std::vector<std::string> pts;
    for (const Eigen::Vector2d& p : outline)
      pts.push_back(fmt::format("[{}, {}]", num(p[0]), num(p[1])));
    outlines.push_back(array(pts));
  }
  o.add("outlines", array(outlines));
  return o.text();
}

std::string mag_cloud_json(const capture::RecorderState& s) {
  json::Object o(4);
  o.add("samples", integer(static_cast<long long>(s.mag_samples)));
  std::vector<std::string> points;
  for (const Eigen::Vector3d& p : s.mag_points) points.push_back(vec(p));
  o.add("points", array(points));
  o.add("ellipsoid", s.mag_ellipsoid ? ellipsoid_json(*s.mag_ellipsoid) : "null");
  o.add("fit_message", str(s.mag_fit_message));
  return o.text();
}

std::string replay_json(const ReplayPosition& r) {
  json::Object o(4);
  o.add("t_s", num(r.t_s)).add("end_s", num(r.end_s)).add("step_s", num(r.step_s));
  return o.text();
}

}  // namespace

std::string to_json(const ViewState& v) {
  const capture::RecorderState& s = v.live;
  json::Object o(2);
  o.add("recorded_s", num(s.recorded_s));
  o.add("stream", stream_json(s)).add("hold", hold_json(s)).add("coverage", coverage_json(s));
  o.add("rotation", rotation_json(s)).add("fit", fit_json(s));
  o.add("completion", completion_json(s.completion));
  o.add("mag", mag_cloud_json(s));
  o.add("done", boolean(v.done)).add("end", str(v.end));
  o.add("calibration", v.calibration ? calibration_json(v) : "null");
  o.add("calibration_error", str(v.calibration_error));
  o.add("report", boolean(v.report));
  o.add("replay", v.replay ? replay_json(*v.replay) : "null");
  return o.text() + "\n";
}

}  // namespace plumb::view
