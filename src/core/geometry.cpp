#include "plumb/core/geometry.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "core/point_normaliser.hpp"

namespace plumb {

std::optional<Ellipsoid> fit_sphere(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) return std::nullopt;
  const detail::PointNormaliser nrm(points);
  // |p|² = 2·cᵀp + (r² − |c|²)
  Eigen::MatrixXd D(points.size(), 4);
  Eigen::VectorXd rhs(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = nrm.to(points[i]);
    const auto r = static_cast<Eigen::Index>(i);
    D.row(r) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0;
    rhs[r] = p.squaredNorm();
  }
  const Eigen::Vector4d th = D.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector3d c = th.head<3>();
  const double r2 = th[3] + c.squaredNorm();
  if (!(r2 > 0) || !c.allFinite()) return std::nullopt;
  return nrm.back({c, Eigen::Matrix3d::Identity() / r2});
}

std::vector<Eigen::Vector3d> icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(f.size() * 4);
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  return v;
}

}  // namespace plumb
