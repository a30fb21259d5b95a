// The live page's state: a simulated protocol fed through the live session, its snapshot
// (capture::snapshot) and that snapshot's JSON (view::to_json) read back; the replay of a
// finished log (view::replay) against the session fed directly.

#include "plumb/view/state_json.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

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

TEST(ViewState, ReplayKeepsTheSessionsStateEveryStep) {
  const auto rec = sim::simulate_protocol(protocol(12));
  const Replay r = replay(rec.log, {}, 0.5, "sim");
  ASSERT_GE(r.states.size(), 2u);
  EXPECT_EQ(r.t_s.front(), 0.0);
  EXPECT_NEAR(r.t_s.back(), rec.log.t_s.back() - rec.log.t_s.front(), 1e-9);
  for (std::size_t i = 1; i < r.t_s.size(); ++i) EXPECT_GT(r.t_s[i], r.t_s[i - 1]);
  // Half way and at the end, the state is the session's fed up to that sample.
  const double t0 = rec.log.t_s.front();
  for (const std::size_t i : {r.states.size() / 2, r.states.size() - 1}) {
    const capture::LiveSession s = fed(rec.log, t0 + r.t_s[i] + 1e-9);
    EXPECT_EQ(r.states[i].poses, s.poses().size()) << i;
    EXPECT_EQ(r.states[i].cell_counts, s.cell_counts()) << i;
    EXPECT_EQ(r.states[i].state, s.state()) << i;
  }
  EXPECT_EQ(r.index_at(-1), 0u);
  EXPECT_EQ(r.index_at(1e9), r.states.size() - 1);
  EXPECT_EQ(r.index_at(r.t_s[3] + 0.01), 3u);
}

}  // namespace
}  // namespace plumb::view
