// Speed of the gyroscope fit's inner loop: one motion's rotation, with and without its
// Jacobian, per integration step (docs/gyro_fit.md).
//   ./build/bench/plumb_bench --benchmark_filter=Motion

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "plumb/calib/motion_integration.hpp"

namespace {

// 5 s of a hand-held turn at 100 Hz in raw counts (M ≈ 2e-4 rad/s per count).
plumb::calib::MotionRates motion() {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> w;
  for (int k = 0; k <= 501; ++k) {
    const double s = 0.01 * k;
    t.push_back(s);
    w.emplace_back(32768 + 7000 * std::sin(2 * s), 32768 + 4000 * std::cos(3 * s),
                   32768 + 6000 * std::sin(1.3 * s + 0.4));
  }
  return plumb::calib::motion_rates(t, w, 1, 500);
}

const Eigen::Matrix3d kM = Eigen::Vector3d(2.1e-4, 2.0e-4, 2.05e-4).asDiagonal();
const Eigen::Vector3d kBias(32768, 32768, 32768);

void MotionRotation(benchmark::State& state) {
  const auto m = motion();
  for (auto _ : state) benchmark::DoNotOptimize(plumb::calib::integrate_motion(m, kM, kBias));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * m.steps()));
}
BENCHMARK(MotionRotation);

void MotionRotationWithJacobian(benchmark::State& state) {
  const auto m = motion();
  for (auto _ : state)
    benchmark::DoNotOptimize(plumb::calib::integrate_motion_with_jacobian(m, kM, kBias));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * m.steps()));
}
BENCHMARK(MotionRotationWithJacobian);

}  // namespace
