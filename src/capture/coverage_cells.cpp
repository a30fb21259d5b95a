#include "plumb/capture/coverage_cells.hpp"

#include <fmt/format.h>

#include <cmath>

#include "plumb/core/error.hpp"

namespace plumb::capture {

const std::array<Eigen::Vector3d, kCoverageCells>& coverage_directions() {
  static const std::array<Eigen::Vector3d, kCoverageCells> kDirs = [] {
    std::array<Eigen::Vector3d, kCoverageCells> d;
    // Azimuth order from +x counter-clockwise: +X, +X+Y, +Y, -X+Y, -X, -X-Y, -Y, +X-Y.
    const int ring[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    int k = 0;
    d[k++] = Eigen::Vector3d::UnitZ();
    for (int z : {1, 0, -1})
      for (const auto& xy : ring) d[k++] = Eigen::Vector3d(xy[0], xy[1], z).normalized();
    d[k++] = -Eigen::Vector3d::UnitZ();
    return d;
  }();
  return kDirs;
}

std::string coverage_cell_name(int cell) {
  PLUMB_ENSURE(cell >= 0 && cell < kCoverageCells, "coverage_cell_name: no such cell");
  const Eigen::Vector3d& d = coverage_directions()[static_cast<std::size_t>(cell)];
  std::string out;
  const char axes[] = {'X', 'Y', 'Z'};
  for (int i = 0; i < 3; ++i)
    if (std::abs(d[i]) > 0.1) out += fmt::format("{}{}", d[i] > 0 ? '+' : '-', axes[i]);
  return out;
}

int coverage_cell_of(const Eigen::Vector3d& direction) {
  int best = 0;
  double best_dot = -2;
  const auto& dirs = coverage_directions();
  for (int i = 0; i < kCoverageCells; ++i) {
    const double d = dirs[static_cast<std::size_t>(i)].dot(direction);
    if (d > best_dot) {
      best_dot = d;
      best = i;
    }
  }
  return best;
}

}  // namespace plumb::capture
