// The live page's state: a simulated protocol fed through the live session, its snapshot
// (capture::snapshot) and that snapshot's JSON (view::to_json) read back; the replay of a
// finished log (view::replay) against the batch detection it slices, the motions against
// the protocol's turns.

#include "plumb/view/state_json.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "plumb/capture/pose_progress.hpp"
#include "plumb/core/units.hpp"
#include "plumb/detect/poses.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/view/replay.hpp"
#include "support/test_support.hpp"

namespace plumb::view {
namespace {

// The MPU-6050-like part `plumb simulate` makes (raw counts), a still start and `poses` holds.
sim::ProtocolOptions protocol(int poses, std::uint64_t seed = 7) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.poses = poses;
  o.rate_hz = 100;
  o.still_start_s = 12;
  o.hold_s = 3;
  o.move_s = 2;
  o.accel.input_units = AccelUnits::kCounts;
  o.accel.output_units = AccelUnits::kG;
  o.accel.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) / 16384.0;
  o.accel.bias << 15, -85, 223;
  o.gyro.input_units = GyroUnits::kCounts;
  o.gyro.output_units = GyroUnits::kDegPerSecond;
  o.gyro.matrix = Eigen::Matrix3d::Identity() / 131.0;
  o.quantize = true;
  return o;
}

capture::LiveSession fed(const io::ImuLog& log, double until_s = 1e300) {
  capture::LiveSession s;
  for (std::size_t i = 0; i < log.size() && log.t_s[i] < until_s; ++i)
    s.add(log.t_s[i], log.accel_raw[i], &log.gyro_raw[i]);
  return s;
}

TEST(ViewState, JsonIsTheSessionsStateAtEachMoment) {
  const auto rec = sim::simulate_protocol(protocol(24));
  for (const double until : {5.0, 40.0, 1e300}) {
    const capture::LiveSession s = fed(rec.log, until);
    const ViewState v(capture::snapshot(s));
    const YAML::Node j = YAML::Load(to_json(v));
    SCOPED_TRACE(until);
    EXPECT_EQ(j["coverage"]["poses"].as<std::size_t>(), s.poses().size());
    EXPECT_EQ(j["coverage"]["pose_list"].size(), s.poses().size());
    EXPECT_EQ(j["coverage"]["cells_covered"].as<int>(), s.cells_covered());
    EXPECT_EQ(j["coverage"]["suggested_cell"].as<int>(), s.suggested_cell());
    EXPECT_EQ(j["hold"]["state"].as<std::string>(), capture::to_string(s.state()));
    ASSERT_EQ(j["coverage"]["cells"].size(), std::size_t{capture::kCoverageCells});
    for (int c = 0; c < capture::kCoverageCells; ++c) {
      EXPECT_EQ(j["coverage"]["cells"][c]["poses"].as<int>(),
                s.cell_counts()[static_cast<std::size_t>(c)])
          << c;
      EXPECT_EQ(j["coverage"]["cells"][c]["name"].as<std::string>(),
                capture::coverage_cell_name(c));
    }
    // Each pose in the cell its direction falls in, the counts the sum of them.
    std::array<int, capture::kCoverageCells> counted{};
    for (std::size_t i = 0; i < s.poses().size(); ++i) {
      const int cell = j["coverage"]["pose_list"][i]["cell"].as<int>();
      EXPECT_EQ(cell, capture::coverage_cell_of(s.pose_directions()[i]));
      ++counted[static_cast<std::size_t>(cell)];
    }
    EXPECT_EQ(counted, s.cell_counts());
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(j["rotation"]["deg"][k].as<double>(), s.rotation_deg()[k]);  // full precision
  }
}

TEST(ViewState, PoseCountIsTheProtocolsAndTheBatchDetectorsOnAClearProtocol) {
  // 24 holds of 3 s apart from 12 s still start: the live session's poses (the still start
  // included) and the batch detector's still intervals (inspect's count) both number them.
  const auto rec = sim::simulate_protocol(protocol(24));
  const capture::LiveSession s = fed(rec.log);
  const capture::RecorderState st = capture::snapshot(s);
  EXPECT_EQ(st.poses, 24u);
  const detect::PoseDetection batch = detect::detect_poses(rec.log, {});
  EXPECT_EQ(batch.poses.size(), st.poses);
  // The live fit: every parameter's amplification, the weak ones above the warn level.
  ASSERT_EQ(st.fit, capture::LiveFitStatus::kFitted);
  ASSERT_EQ(st.amplification.size(), 9u);
  EXPECT_EQ(st.amplification[0].name, "b_x");
  EXPECT_EQ(st.worst_amplification, s.fit()->worst_amplification);
  EXPECT_EQ(st.weak_parameters, s.fit()->weak_parameters);
}

// The poses of detect_poses on the whole log whose hold ended by `t` (log time from 0).
std::size_t poses_by(const detect::PoseDetection& d, double t0, double t) {
  std::size_t n = 0;
  for (const auto& p : d.poses) n += p.t_end_s - t0 <= t ? 1 : 0;
  return n;
}

TEST(ViewState, ReplayIsTheBatchDetectionSlicedAtEachStep) {
  const auto rec = sim::simulate_protocol(protocol(12));
  const Replay r = replay(rec.log, {}, 0.5, "sim");
  ASSERT_GE(r.states.size(), 2u);
  EXPECT_EQ(r.t_s.front(), 0.0);
  EXPECT_NEAR(r.t_s.back(), rec.log.t_s.back() - rec.log.t_s.front(), 1e-9);
  for (std::size_t i = 1; i < r.t_s.size(); ++i) EXPECT_GT(r.t_s[i], r.t_s[i - 1]);
  // The detection is inspect's (the library call it makes, its default options).
  const detect::PoseDetection batch = detect::detect_poses(rec.log, {});
  ASSERT_EQ(r.detection.poses.size(), batch.poses.size());
  EXPECT_EQ(batch.poses.size(), 12u);
  const double t0 = rec.log.t_s.front();
  // Each state: the poses whose hold had ended, their cells those of a progress fed them;
  // still exactly when the time lies in one of the still intervals found.
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const capture::RecorderState& st = r.states[i];
    const std::size_t n = poses_by(batch, t0, r.t_s[i]);
    ASSERT_EQ(st.poses, n) << i;
    capture::PoseProgress fed;
    for (std::size_t k = 0; k < n; ++k) fed.add(batch.poses[k]);
    EXPECT_EQ(st.cell_counts, fed.cell_counts()) << i;
    bool inside = false;
    for (const auto& p : batch.poses)
      for (const auto& part : p.parts)
        inside = inside || (rec.log.t_s[part.begin] - t0 <= r.t_s[i] + 1e-9 &&
                            r.t_s[i] <= rec.log.t_s[part.end - 1] - t0 + 1e-9);
    const bool in_start = !st.still_start_done;
    if (!in_start) {
      EXPECT_EQ(st.state == capture::LiveState::kStill, inside) << i << " at " << r.t_s[i];
    }
  }
  // The still start: counted down before its end, the first pose once it is held.
  const capture::RecorderState& early = r.states[r.index_at(1.0)];  // 12 s still start
  EXPECT_EQ(early.state, capture::LiveState::kStillStart);
  EXPECT_FALSE(early.still_start_done);
  EXPECT_GT(early.still_start_remaining_s, 10.0);
  EXPECT_TRUE(r.states.back().still_start_done);
  EXPECT_EQ(r.states.back().poses, batch.poses.size());
  EXPECT_TRUE(r.states.back().completion.missing.size() > 0);  // 12 poses of the 20 needed
  EXPECT_EQ(r.index_at(-1), 0u);
  EXPECT_EQ(r.index_at(1e9), r.states.size() - 1);
  EXPECT_EQ(r.index_at(r.t_s[3] + 0.01), 3u);
}

// A tumble with no still start (short holds only): the live session never finishes its
// still start, the batch detector takes the quietest windows, and the replay shows its poses.
TEST(ViewState, ReplayOfShortHoldsHasTheBatchDetectorsPoses) {
  sim::ProtocolOptions o = protocol(24);
  o.still_start_s = 1.5;
  o.hold_s = 1.5;
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 0.005;
  const auto rec = sim::simulate_protocol(o);
  const capture::LiveSession live = fed(rec.log);
  EXPECT_FALSE(live.still_start_done());
  const detect::PoseDetection batch = detect::detect_poses(rec.log, {});
  ASSERT_EQ(batch.still_start.rule, detect::StillRule::kQuietestWindows);
  const Replay r = replay(rec.log, {}, 0.5, "sim");
  EXPECT_EQ(r.states.back().poses, batch.poses.size());
  EXPECT_GE(batch.poses.size(), 20u);
  EXPECT_TRUE(r.states.front().still_start_done);  // nothing to count down
}

// The motions between holds against the protocol's known orientations. Each pose's gravity
// direction is the mean of N = hold × rate samples of per-sample noise σ = density·√rate [g]
// on |g| = 1, so its error is σ/√N rad per tangential axis; a motion's axis × angle is the
// difference of two such directions (√2 of it), and the fit's mapping (9 parameters from 24
// poses of the same noise) adds at most as much again: the bound is 5 × 2√2 · σ/√N.
TEST(ViewState, MotionsAreTheProtocolsTurns) {
  sim::ProtocolOptions o = protocol(24);
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 0.005;
  const auto rec = sim::simulate_protocol(o);
  const Replay r = replay(rec.log, {}, 0.5, "sim");
  const capture::RecorderState& end = r.states.back();
  ASSERT_EQ(end.poses, 24u);
  ASSERT_EQ(end.motions.size(), 23u);
  const double sigma = o.accel_noise_density * std::sqrt(o.rate_hz);
  const double bound_rad = 5 * 2 * std::sqrt(2.0) * sigma / std::sqrt(o.hold_s * o.rate_hz);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < end.motions.size(); ++i) {
    const Eigen::Vector3d u0 = rec.orientations[i].conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u1 = rec.orientations[i + 1].conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d c = u0.cross(u1);
    const Eigen::Vector3d truth = c.normalized() * std::atan2(c.norm(), u0.dot(u1));
    const capture::LiveMotion& m = end.motions[i];
    const Eigen::Vector3d got = m.axis * m.angle_deg / kDegPerRad;
    EXPECT_LE((got - truth).norm(), bound_rad) << "motion " << i;
    // Between the two holds.
    EXPECT_GE(m.t_begin_s, rec.log.t_s.front() + rec.holds[i].first);
    EXPECT_LE(m.t_end_s, rec.log.t_s.front() + rec.holds[i + 1].second);
    EXPECT_LT(m.t_begin_s, m.t_end_s);
    sum += m.axis.cwiseAbs() * m.angle_deg;
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(end.rotation_deg[k], sum[k], 1e-9);
  // The JSON has them: the count and each one.
  const YAML::Node j = YAML::Load(to_json(ViewState(end)));
  EXPECT_EQ(j["rotation"]["motions"].as<std::size_t>(), 23u);
  EXPECT_EQ(j["rotation"]["motion_list"].size(), 23u);
  EXPECT_EQ(j["rotation"]["motion_list"][5]["angle_deg"].as<double>(), end.motions[5].angle_deg);
}

}  // namespace
}  // namespace plumb::view
