// The simulator's ways of recording as people do: holds of uneven length, slow turns into
// the last poses, turns through a direction no hold visits.

#include "plumb/sim/protocol_simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "plumb/core/units.hpp"

namespace plumb::sim {
namespace {

// Noiseless, identity models in g and rad/s: the gyroscope reads the body rate itself.
ProtocolOptions clean(std::uint64_t seed) {
  ProtocolOptions o;
  o.seed = seed;
  o.poses = 25;
  o.still_start_s = 5;
  o.hold_s = 2;
  o.move_s = 1.5;
  o.shuffle_poses = true;
  o.record_truth = true;
  o.accel.input_units = o.accel.output_units = AccelUnits::kG;
  o.gyro.input_units = o.gyro.output_units = GyroUnits::kRadPerSecond;
  return o;
}

Eigen::Vector3d body_up(const Eigen::Quaterniond& q_w_b) {
  return q_w_b.conjugate() * Eigen::Vector3d::UnitZ();
}

bool in_a_hold(const ProtocolRecording& r, double t) {
  return std::any_of(r.holds.begin(), r.holds.end(),
                     [t](const auto& h) { return t >= h.first && t < h.second; });
}

TEST(ProtocolSimulator, HoldsSpreadOverTheirRange) {
  ProtocolOptions o = clean(3);
  o.hold_spread_s = 1.0;
  const ProtocolRecording r = simulate_protocol(o);
  ASSERT_EQ(r.holds.size(), 25u);
  double lo = 1e9, hi = 0;
  for (std::size_t i = 1; i < r.holds.size(); ++i) {
    const double d = r.holds[i].second - r.holds[i].first;
    EXPECT_GE(d, 1.0);
    EXPECT_LE(d, 3.0);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  // 24 uniform draws over 2 s: the odds of all within one half are 2 * 2^-24.
  EXPECT_LT(lo, 2.0);
  EXPECT_GT(hi, 2.0);
}

TEST(ProtocolSimulator, SlowTurnPosesComeLastAndTurnNoFasterThanAsked) {
  ProtocolOptions o = clean(5);
  o.slow_turn_poses = 3;
  o.slow_turn_up = -Eigen::Vector3d::UnitZ();
  o.slow_turn_dps = 15;
  const ProtocolRecording r = simulate_protocol(o);
  const std::size_t n = r.orientations.size();
  // The three poses nearest z down are the last three.
  double least_last = 1, most_before = -1;
  for (std::size_t i = 1; i < n; ++i) {
    const double down = body_up(r.orientations[i]).dot(o.slow_turn_up);
    if (i + 3 >= n)
      least_last = std::min(least_last, down);
    else
      most_before = std::max(most_before, down);
  }
  EXPECT_GT(least_last, most_before);
  // Between the last four holds the turn peaks at the rate asked (to the sampling of its
  // minimum-jerk profile, whose rate changes by < 1e-3 of its peak a sample near the top).
  const double from_t = r.holds[n - 4].second;
  double peak = 0, fast_before = 0;
  for (std::size_t k = 0; k < r.log.size(); ++k) {
    const double rate_dps = r.log.gyro_raw[k].norm() * kDegPerRad;
    if (r.log.t_s[k] >= from_t)
      peak = std::max(peak, rate_dps);
    else
      fast_before = std::max(fast_before, rate_dps);
  }
  EXPECT_LE(peak, 15.0 * (1 + 1e-9));
  EXPECT_GT(peak, 15.0 * (1 - 1e-3));
  EXPECT_GT(fast_before, 30.0);  // the other moves are quick hand turns
}

TEST(ProtocolSimulator, TurnsViaADirectionPassThroughItAndNoHoldIsThere) {
  ProtocolOptions o = clean(7);
  o.poses = 40;
  o.avoid_up = Eigen::Vector3d::UnitX();
  o.turn_via_up = Eigen::Vector3d::UnitX();
  o.slow_turn_dps = 15;
  const ProtocolRecording r = simulate_protocol(o);
  const double cos60 = 0.5;
  for (const auto& q : r.orientations) EXPECT_LT(body_up(q).x(), cos60);
  // Each move comes within a sample's turn (15 deg/s at 100 Hz: 0.15 deg) of +x up, and
  // turns no faster than asked.
  const double near = std::cos(0.2 / kDegPerRad);
  std::size_t moves = 0, through = 0;
  bool in_move = false, seen = false;
  for (std::size_t k = 0; k < r.log.size(); ++k) {
    const double t = r.log.t_s[k];
    EXPECT_LE(r.log.gyro_raw[k].norm() * kDegPerRad, 15.0 * (1 + 1e-9)) << t;
    const bool moving = t >= r.holds.front().second && !in_a_hold(r, t);
    if (moving && !in_move) seen = false;
    if (moving) seen = seen || body_up(r.truth_q_w_b[k]).x() > near;
    if (!moving && in_move) {
      ++moves;
      through += seen;
    }
    in_move = moving;
  }
  EXPECT_EQ(moves, r.holds.size() - 1);
  EXPECT_EQ(through, moves);
}

}  // namespace
}  // namespace plumb::sim
