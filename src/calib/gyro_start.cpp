#include "calib/gyro_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>
#include <utility>

namespace plumb::calib::detail {

Matrix9 scaled_signs(double s, const Eigen::Vector3d& sg) {
  Matrix9 M = Matrix9::Zero();
  M[0] = s * sg[0];
  M[4] = s * sg[1];
  M[8] = s * sg[2];
  return M;
}

namespace {

// The rotation angle [rad] that turns g_from into g_to about the unit axis n, in the sense of
// the motion cost (g_to = Rᵀ·g_from, R turning by the angle about n), in [0, 2π), and the
// weight of that angle: the product of the two directions' components across n (an axis near
// gravity leaves the angle undetermined). A fixed-axis view of the motion.
std::pair<double, double> angle_about(const Eigen::Vector3d& n, const Eigen::Vector3d& g_from,
                                      const Eigen::Vector3d& g_to) {
  const Eigen::Vector3d pf = g_from - g_from.dot(n) * n, pt = g_to - g_to.dot(n) * n;
  const double turned = -std::atan2(n.dot(pf.cross(pt)), pf.dot(pt));
  return {turned < 0 ? turned + 2 * M_PI : turned, pf.norm() * pt.norm()};
}

// The scale for the signs `sg` in closed form: each motion's raw rates, integrated, point
// along the axis it turned about (signs applied) and their length times the scale is the angle
// it turned; the angle is read off the two gravity directions about that axis. The weighted
// median of the per-motion ratios, robust to motions that did not turn about one axis.
// Unset when no motion turns about an axis away from gravity.
std::optional<double> closed_form_scale(const std::vector<Motion>& motions,
                                        const Eigen::Vector3d& bias, const Eigen::Vector3d& sg) {
  std::vector<std::pair<double, double>> ratios;  // (rad per raw unit·s, weight)
  double total = 0;
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const Eigen::Vector3d v = sg.cwiseProduct(m.data.w_integral - m.data.duration_s * bias);
    if (!(v.norm() > 0)) continue;
    const auto [angle, weight] = angle_about(v.normalized(), m.g_from, m.g_to);
    if (!(weight > 1e-3)) continue;
    ratios.emplace_back(angle / v.norm(), weight);
    total += weight;
  }
  if (ratios.empty()) return std::nullopt;
  std::sort(ratios.begin(), ratios.end());
  double acc = 0;
  for (const auto& [r, w] : ratios)
    if ((acc += w) >= 0.5 * total) return r > 0 ? std::optional<double>(r) : std::nullopt;
  return std::nullopt;
}

// The scale-only model's cost over the used motions at scale `s`, with its first derivative
// and Gauss–Newton curvature in s, from one integration per motion.
struct ScalePass {
  double cost = 0, jtj = 0, jtr = 0;
};
ScalePass scale_pass(const std::vector<Motion>& motions, const Eigen::Vector3d& bias,
                     const Eigen::Vector3d& sg, double s) {
  ScalePass p;
  const Eigen::Matrix3d dM = sg.asDiagonal();  // dM/ds
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const MotionTurn t = integrate_motion_along(m.data, s * dM, bias, dM);
    const Eigen::Vector3d pred = t.q.conjugate() * m.g_from, r = m.g_to - pred;
    const Eigen::Vector3d ds = -pred.cross(t.turn);  // −[p]×·δθ
    p.cost += r.squaredNorm();
    p.jtj += ds.squaredNorm();
    p.jtr += ds.dot(r);
  }
  return p;
}

// The scale that minimises the scale-only model's cost over all used motions, from `s`:
// Gauss–Newton in s, a step that raises the cost halved; the same minimum the golden-section
// search of earlier versions found (to 1e-10 in s rather than its 7e-6).
double refine_scale(const std::vector<Motion>& motions, const Eigen::Vector3d& bias,
                    const Eigen::Vector3d& sg, double s) {
  double best_s = s, best_cost = std::numeric_limits<double>::infinity(), step = 0;
  for (int it = 0; it < 60; ++it) {
    const ScalePass p = scale_pass(motions, bias, sg, s);
    if (!(p.cost <= best_cost)) {  // the last step went too far
      step *= 0.5;
      if (std::abs(step) <= 1e-10 * best_s) break;
      s = best_s + step;
      continue;
    }
    best_s = s;
    best_cost = p.cost;
    if (!(p.jtj > 0)) break;
    // Steps of more than half the scale are cut: the cost is far from quadratic there.
    step = std::clamp(-p.jtr / p.jtj, -0.5 * s, 0.5 * s);
    if (std::abs(step) <= 1e-10 * s) break;
    // A step this small is taken without a pass to confirm it: the cost is quadratic in s
    // there, and the next step would be below 1e-14 of s.
    if (std::abs(step) <= 1e-7 * s) return s + step;
    s += step;
  }
  return best_s;
}

// The scale-only start's coarse search over all eight sign sets, each with the scales `of` it
// gives, on a dozen motions: the best (signs, scale); scale 0 when none is finite.
template <typename ScalesOf>
std::pair<Eigen::Vector3d, double> best_signs_and_scale(const std::vector<Motion>& probe,
                                                        const Eigen::Vector3d& bias, ScalesOf of) {
  double best_cost = std::numeric_limits<double>::infinity();
  std::pair<Eigen::Vector3d, double> best{Eigen::Vector3d::Ones(), 0.0};
  for (int code = 0; code < 8; ++code) {
    const Eigen::Vector3d sg((code & 1) ? -1 : 1, (code & 2) ? -1 : 1, (code & 4) ? -1 : 1);
    for (const double s : of(sg)) {
      const double c = total_cost(probe, scaled_signs(s, sg), bias);
      if (c < best_cost) {
        best_cost = c;
        best = {sg, s};
      }
    }
  }
  return best;
}

}  // namespace

// When no sign set gives a closed-form scale (no motion turns away from gravity's axis), the
// coarse search of old picks them: s over ten decades in quarter decades.
Matrix9 initial_matrix(const std::vector<Motion>& motions, const Eigen::Vector3d& bias) {
  std::vector<Motion> probe;
  for (const auto& m : motions)
    if (m.info.used && probe.size() < 12) probe.push_back(m);
  auto [signs, s] = best_signs_and_scale(probe, bias, [&](const Eigen::Vector3d& sg) {
    const auto cf = closed_form_scale(motions, bias, sg);
    return cf ? std::vector<double>{*cf} : std::vector<double>{};
  });
  if (!(s > 0))
    std::tie(signs, s) = best_signs_and_scale(probe, bias, [](const Eigen::Vector3d&) {
      std::vector<double> grid;
      for (double e = -7; e <= 3; e += 0.25) grid.push_back(std::pow(10.0, e));
      return grid;
    });
  return scaled_signs(refine_scale(motions, bias, signs, s), signs);
}

}  // namespace plumb::calib::detail
