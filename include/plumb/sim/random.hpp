#pragma once
/// \file
/// Random draws that a seed reproduces on every compiler.
///
/// A constructor's arguments are evaluated in an unspecified order: g++ fills
/// `Eigen::Vector3d(nd(rng), nd(rng), nd(rng))` from z to x, clang from x to z, so the same seed
/// gave a different recording with each. These draw x, then y, then z (then w).

#include <Eigen/Core>
#include <random>

namespace plumb::sim {

/// Three draws of `nd` from `rng`, in the order x, y, z.
template <class Rng>
Eigen::Vector3d draw3(std::normal_distribution<double>& nd, Rng& rng) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = nd(rng);
  return v;
}

/// Four draws of `nd` from `rng`, in order (a random rotation's quaternion, normalized).
template <class Rng>
Eigen::Vector4d draw4(std::normal_distribution<double>& nd, Rng& rng) {
  Eigen::Vector4d v;
  for (int k = 0; k < 4; ++k) v[k] = nd(rng);
  return v;
}

}  // namespace plumb::sim
