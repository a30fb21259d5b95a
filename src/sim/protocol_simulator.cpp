#include "plumb/sim/protocol_simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/core/rotation.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/sim/random.hpp"

namespace plumb::sim {
namespace {

// Minimum-jerk profile and its derivative, tau in [0, 1].
double smooth(double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); }
double smooth_dot(double tau) { return 30 * tau * tau * (1 - tau) * (1 - tau); }

// The tumble's rotation after `t` seconds: the magnetometer simulator's incommensurate
// rates, scaled to about `rate_dps`.
Eigen::Quaterniond tumble_rotation(double t, double rate_dps) {
  const double f = 2 * kPi * rate_dps / 25.0;
  return Eigen::Quaterniond(Eigen::AngleAxisd(f * 0.031 * t, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(f * 0.0171 * t, Eigen::Vector3d::UnitX()) *
                            Eigen::AngleAxisd(f * 0.0529 * t, Eigen::Vector3d::UnitZ()));
}

// The hand's linear acceleration: a Gauss-Markov process per world axis (correlation time
// 0.5 s), RMS 1: broadband like a hand's, not a few clean lines.
struct HandMotion {
  std::mt19937_64 rng;
  std::normal_distribution<double> nd;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  explicit HandMotion(std::uint64_t seed) : rng(seed * 7 + 8) { a = draw3(nd, rng); }
  Eigen::Vector3d step(double dt) {
    const double phi = std::exp(-dt / 0.5);
    a = phi * a + std::sqrt(1 - phi * phi) * draw3(nd, rng);
    return a;
  }
};

}  // namespace

std::vector<Eigen::Vector3d> spread_directions(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5eed5eedULL);
  std::normal_distribution<double> nd;
  const Eigen::Quaterniond spin = Eigen::Quaterniond(sim::draw4(nd, rng).normalized());
  std::vector<Eigen::Vector3d> out;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    out.push_back(spin * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z));
  }
  return out;
}

bool ProtocolOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(rate_hz > 0 && rate_hz <= 1e5)) return bad("the rate must be in (0, 100000] Hz");
  if (poses < 0 || poses > 100000) return bad("poses must be 0 to 100000");
  if (poses == 0 && !(tumble_s > 0)) return bad("a recording without poses needs a tumble");
  if (!(tumble_s >= 0) || !(tumble_rate_dps > 0) || !(hand_accel >= 0))
    return bad("the tumble's length and hand acceleration must be >= 0, its rate > 0");
  if (!(still_start_s >= 0) || !(hold_s > 0) || !(move_s > 0))
    return bad("the still start must be >= 0 s, holds and moves > 0 s");
  // The recording is held in memory: a few hundred bytes a sample.
  const double slow_s = slow_turn_dps > 0 ? 2 * 1.875 * 180.0 / slow_turn_dps : 0.0;
  const double samples =
      rate_hz * (still_start_s + poses * (hold_s + hold_spread_s + move_s) +
                 (turn_via_up.norm() > 0 ? poses : slow_turn_poses) * slow_s + tumble_s);
  if (!(samples <= 5e7))
    return bad(
        fmt::format("{:.3g} samples are more than the 5e7 a simulation holds in memory", samples));
  if (!(gravity > 0)) return bad("|g| must be positive");
  for (double v : {accel_noise_density, accel_bias_walk, gyro_noise_density, gyro_bias_walk})
    if (!(v >= 0 && std::isfinite(v))) return bad("noise figures must be >= 0");
  if (!(timestamp_jitter >= 0 && timestamp_jitter < 0.5))
    return bad("the timestamp jitter must be in [0, 0.5) of a period");
  if (!(temp_tau_s > 0)) return bad("the warm-up time constant must be positive");
  if (!(hold_spread_s >= 0 && hold_spread_s < hold_s))
    return bad("the hold's spread must be >= 0 s and less than the hold");
  if (slow_turn_poses < 0 || slow_turn_poses >= std::max(poses, 1))
    return bad("the slow-turn poses must be fewer than the poses");
  if ((slow_turn_poses > 0 || turn_via_up.norm() > 0) &&
      !(slow_turn_dps > 0.1 && slow_turn_dps <= 1000))
    return bad("the slow turns' rate must be in (0.1, 1000] deg/s");
  if ((slow_turn_poses > 0 && !(slow_turn_up.norm() > 0)) || !turn_via_up.allFinite())
    return bad("the slow turns' directions must be finite, the poses' nonzero");
  return true;
}

namespace {

// The up direction of each pose: spread, less those near avoid_up, optionally shuffled.
std::vector<Eigen::Vector3d> pose_directions(const ProtocolOptions& o) {
  auto dirs = spread_directions(o.poses, o.seed);
  if (o.avoid_up.norm() > 0) {
    const Eigen::Vector3d up = o.avoid_up.normalized();
    const double c = std::cos(o.avoid_deg / kDegPerRad);
    dirs.erase(std::remove_if(dirs.begin(), dirs.end(),
                              [&](const Eigen::Vector3d& u) { return u.dot(up) > c; }),
               dirs.end());
  }
  if (o.shuffle_poses && dirs.size() > 2) {
    std::mt19937_64 rng_order(o.seed * 7 + 7);
    std::shuffle(dirs.begin() + 1, dirs.end(), rng_order);  // the still start stays first
  }
  if (o.slow_turn_poses > 0 && dirs.size() > 2) {
    // The poses nearest slow_turn_up last, in their order; the still start stays first.
    const Eigen::Vector3d up = o.slow_turn_up.normalized();
    std::vector<double> closeness;
    for (std::size_t i = 1; i < dirs.size(); ++i) closeness.push_back(dirs[i].dot(up));
    std::sort(closeness.begin(), closeness.end(), std::greater<>());
    const std::size_t n = std::min<std::size_t>(o.slow_turn_poses, closeness.size());
    const double cut = closeness[n - 1];
    std::stable_partition(dirs.begin() + 1, dirs.end(),
                          [&](const Eigen::Vector3d& u) { return u.dot(up) < cut; });
  }
  return dirs;
}

// A stretch of the recording: a hold, a move (straight or through a waypoint) or the tumble.
struct Segment {
  double t0, t1;
  Eigen::Quaterniond from;  // R_w_b at the start (a hold's throughout)
  bool moving;
  Eigen::Vector3d phi;  // rotation vector of a move, in the start's body frame
  bool tumble = false;
  // A move through a waypoint: phi to it, then via_phi (in its body frame), one profile.
  Eigen::Quaterniond via = Eigen::Quaterniond::Identity();
  Eigen::Vector3d via_phi = Eigen::Vector3d::Zero();
};

// Hold 0 (the still start), then move, hold, move, hold ..., then the tumble; the holds'
// times into rec.holds. Returns the segments and the recording's length in `t`.
std::vector<Segment> segments(const ProtocolOptions& o, const std::vector<Eigen::Vector3d>& dirs,
                              ProtocolRecording& rec, double& t) {
  std::vector<Segment> segs;
  t = 0;
  const int poses = static_cast<int>(dirs.size());
  if (poses > 0) {
    segs.push_back({t, t + o.still_start_s, rec.orientations[0], false, Eigen::Vector3d::Zero()});
    t += o.still_start_s;
  }
  // A minimum-jerk turn peaks at 1.875 times its mean rate.
  auto slow_move_s = [&](const Eigen::Vector3d& phi) {
    return std::max(0.2, 1.875 * phi.norm() * kDegPerRad / o.slow_turn_dps);
  };
  auto move = [&](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, bool slow) {
    const Eigen::Vector3d phi = log_so3(a.conjugate() * b);
    const double d = slow ? slow_move_s(phi) : o.move_s;
    segs.push_back({t, t + d, a, true, phi});
    t += d;
  };
  // One slow turn from a to b through `via`, without stopping there.
  auto move_via = [&](const Eigen::Quaterniond& a, const Eigen::Quaterniond& via,
                      const Eigen::Quaterniond& b) {
    Segment sg{t, t, a, true, log_so3(a.conjugate() * via)};
    sg.via = via;
    sg.via_phi = log_so3(via.conjugate() * b);
    sg.t1 = t + slow_move_s(Eigen::Vector3d(sg.phi.norm() + sg.via_phi.norm(), 0, 0));
    t = sg.t1;
    segs.push_back(sg);
  };
  std::uniform_real_distribution<double> hold_draw(o.hold_s - o.hold_spread_s,
                                                   o.hold_s + o.hold_spread_s);
  std::mt19937_64 rng_hold(o.seed * 7 + 8);
  for (int i = 1; i < poses; ++i) {
    const Eigen::Quaterniond& prev = rec.orientations[i - 1];
    const Eigen::Quaterniond& next = rec.orientations[i];
    if (o.turn_via_up.norm() > 0) {
      // The smallest turn that brings turn_via_up up: prev·R with R·turn_via_up = prev's up.
      const Eigen::Quaterniond via =
          (prev * Eigen::Quaterniond::FromTwoVectors(o.turn_via_up, dirs[i - 1])).normalized();
      move_via(prev, via, next);
    } else {
      move(prev, next, i >= poses - o.slow_turn_poses);
    }
    const double hold = o.hold_spread_s > 0 ? hold_draw(rng_hold) : o.hold_s;
    segs.push_back({t, t + hold, next, false, Eigen::Vector3d::Zero()});
    t += hold;
  }
  for (const auto& s : segs)
    if (!s.moving) rec.holds.emplace_back(s.t0, s.t1);
  if (o.tumble_s > 0) {
    const Eigen::Quaterniond tumble_start =
        rec.orientations.empty() ? Eigen::Quaterniond::Identity() : rec.orientations.back();
    segs.push_back({t, t + o.tumble_s, tumble_start, true, Eigen::Vector3d::Zero(), true});
    t += o.tumble_s;
  }
  return segs;
}

}  // namespace

ProtocolRecording simulate_protocol(const ProtocolOptions& o) {
  require_valid(o, "simulation options");
  ProtocolRecording rec;
  std::mt19937_64 rng_yaw(o.seed * 7 + 1), rng_an(o.seed * 7 + 2), rng_ab(o.seed * 7 + 3),
      rng_gn(o.seed * 7 + 4), rng_gb(o.seed * 7 + 5), rng_jit(o.seed * 7 + 6);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(-1.0, 1.0);

  // Orientation of each pose: the body direction u points up, with a random yaw.
  const auto dirs = pose_directions(o);
  for (const auto& u : dirs) {
    // R_w_b such that R_w_bᵀ·e_z = u, i.e. R_w_b·u = e_z.
    const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(u, Eigen::Vector3d::UnitZ());
    const Eigen::Quaterniond yaw(Eigen::AngleAxisd(kPi * ud(rng_yaw), Eigen::Vector3d::UnitZ()));
    rec.orientations.push_back((yaw * tilt).normalized());
  }

  double t = 0;
  const std::vector<Segment> segs = segments(o, dirs, rec, t);
  const Eigen::Quaterniond tumble_start =
      rec.orientations.empty() ? Eigen::Quaterniond::Identity() : rec.orientations.back();
  HandMotion hand(o.seed);

  const double dt = 1.0 / o.rate_hz;
  const auto n = static_cast<std::size_t>(std::floor(t * o.rate_hz));
  const double sa = o.accel_noise_density * std::sqrt(o.rate_hz);
  const double sab = o.accel_bias_walk * std::sqrt(dt);
  const double sg = o.gyro_noise_density * std::sqrt(o.rate_hz);
  const double sgb = o.gyro_bias_walk * std::sqrt(dt);
  Eigen::Vector3d ba = Eigen::Vector3d::Zero(), bg = Eigen::Vector3d::Zero();
  auto& log = rec.log;
  log.source = "simulated";
  log.t_s.reserve(n);
  log.accel_raw.reserve(n);
  if (o.with_gyro) log.gyro_raw.reserve(n);
  const Eigen::Vector3d g_w(0, 0, o.gravity);
  std::size_t seg = 0;
  for (std::size_t k = 0; k < n; ++k) {
    double tk = static_cast<double>(k) * dt;
    if (o.timestamp_jitter > 0 && k > 0) tk += o.timestamp_jitter * dt * 0.5 * ud(rng_jit);
    while (seg + 1 < segs.size() && tk >= segs[seg].t1) ++seg;
    const Segment& s = segs[seg];
    Eigen::Quaterniond q;
    Eigen::Vector3d w_b = Eigen::Vector3d::Zero();
    Eigen::Vector3d a_w = Eigen::Vector3d::Zero();  // the hand's linear acceleration
    if (s.tumble) {
      const double h = 1e-5;
      q = tumble_start * tumble_rotation(tk - s.t0, o.tumble_rate_dps);
      w_b = log_so3(tumble_rotation(tk - s.t0, o.tumble_rate_dps).conjugate() *
                    tumble_rotation(tk - s.t0 + h, o.tumble_rate_dps)) /
            h;
      a_w = o.hand_accel * hand.step(dt);
    } else if (s.moving) {
      const double tau = std::clamp((tk - s.t0) / (s.t1 - s.t0), 0.0, 1.0);
      // The angle along the path (both legs), at the minimum-jerk profile's pace.
      const double l1 = s.phi.norm(), l2 = s.via_phi.norm();
      const double along = smooth(tau) * (l1 + l2);
      const double pace = smooth_dot(tau) / (s.t1 - s.t0) * (l1 + l2);
      if (l2 == 0) {
        q = s.from * exp_so3_quaternion(smooth(tau) * s.phi);
        w_b = smooth_dot(tau) / (s.t1 - s.t0) * s.phi;
      } else if (along < l1) {
        q = s.from * exp_so3_quaternion(along / l1 * s.phi);
        w_b = pace / l1 * s.phi;
      } else {
        q = s.via * exp_so3_quaternion((along - l1) / l2 * s.via_phi);
        w_b = pace / l2 * s.via_phi;
      }
    } else {
      q = s.from;
    }
    const Eigen::Vector3d f_b = q.conjugate() * (g_w + a_w);
    if (o.record_truth) {
      rec.truth_q_w_b.push_back(q);
      rec.truth_gyro_walk.push_back(bg);
      rec.truth_accel_walk.push_back(ba);
    }
    Eigen::Vector3d a = f_b + ba + sa * sim::draw3(nd, rng_an);
    ba += sab * sim::draw3(nd, rng_ab);
    const bool has_temp = std::isfinite(o.temp_start_c);
    const double temp_c =
        has_temp ? o.temp_end_c + (o.temp_start_c - o.temp_end_c) * std::exp(-tk / o.temp_tau_s)
                 : std::nan("");
    if (has_temp) log.temp_c.push_back(temp_c);
    Eigen::Vector3d a_raw = o.accel.invert(a, temp_c);
    if (o.quantize) a_raw = a_raw.array().round().matrix();
    log.t_s.push_back(tk);
    log.accel_raw.push_back(a_raw);
    if (o.with_gyro) {
      // The gyro's output units: rad/s or deg/s; w_b is in rad/s.
      const double unit = o.gyro.output_units == GyroUnits::kDegPerSecond ? kDegPerRad : 1.0;
      Eigen::Vector3d w = unit * w_b + bg + sg * sim::draw3(nd, rng_gn);
      bg += sgb * sim::draw3(nd, rng_gb);
      // A g-sensitive gyro reads G·f more, f the specific force in m/s².
      const Eigen::Vector3d f_mps2 =
          f_b * accel_factor(o.accel.output_units, AccelUnits::kMetersPerSecond2);
      Eigen::Vector3d w_raw = o.gyro.invert(w, f_mps2, temp_c);
      if (o.quantize) w_raw = w_raw.array().round().matrix();
      log.gyro_raw.push_back(w_raw);
    }
  }
  log.rate_hz = n > 1 ? static_cast<double>(n - 1) / (log.t_s.back() - log.t_s.front()) : o.rate_hz;
  log.accel_units = o.accel.input_units;
  if (o.with_gyro) log.gyro_units = o.gyro.input_units;
  return rec;
}

void write_log_csv(const io::ImuLog& log, const std::string& path) {
  std::string out;
  out.reserve(log.size() * 96);
  const bool g = log.has_gyro(), tc = log.has_temp();
  out += "t,ax,ay,az";
  if (g) out += ",gx,gy,gz";
  if (tc) out += ",temp";
  out += '\n';
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& a = log.accel_raw[i];
    fmt::format_to(std::back_inserter(out), "{:.9f},{:.10g},{:.10g},{:.10g}", log.t_s[i], a[0],
                   a[1], a[2]);
    if (g) {
      const auto& w = log.gyro_raw[i];
      fmt::format_to(std::back_inserter(out), ",{:.10g},{:.10g},{:.10g}", w[0], w[1], w[2]);
    }
    if (tc) fmt::format_to(std::back_inserter(out), ",{:.4f}", log.temp_c[i]);
    out += '\n';
  }
  io::write_file_atomic(path, out);
}

}  // namespace plumb::sim
