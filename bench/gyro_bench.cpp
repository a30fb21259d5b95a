// Speed of the gyroscope fit: its inner loop (one motion's rotation, with and without its
// Jacobian, per sample interval: at 100 Hz a step spans two; docs/gyro_fit.md) and the whole fit on
// imu_tk's XSens recording (needs ../shared/data; skipped with a message without it).
//   ./build/bench/plumb_bench --benchmark_filter='Motion|XsensGyro'

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/motion_integration.hpp"
#include "plumb/io/imu_log.hpp"

namespace {

// 5 s of a hand-held turn at 100 Hz in raw counts (M ≈ 2e-4 rad/s per count): samples 1 to
// 500, 499 intervals.
constexpr int64_t kIntervals = 499;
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
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kIntervals);
  state.counters["steps"] = static_cast<double>(m.steps());
}
BENCHMARK(MotionRotation);

void MotionRotationWithJacobian(benchmark::State& state) {
  const auto m = motion();
  for (auto _ : state)
    benchmark::DoNotOptimize(plumb::calib::integrate_motion_with_jacobian(m, kM, kBias));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kIntervals);
  state.counters["steps"] = static_cast<double>(m.steps());
}
BENCHMARK(MotionRotationWithJacobian);

}  // namespace

namespace {

std::string xsens_file(const char* name) {
  return (std::filesystem::path(PLUMB_SHARED_DATA) / "imu_tk" / name).string();
}

// The gyroscope part alone of `plumb calibrate` on imu_tk's XSens recording (log read and
// accelerometer calibrated once, outside the timing): arg 1 is the default model choice
// (four fits), arg 0 the matrix model alone.
void XsensGyro(benchmark::State& state) {
  if (!std::filesystem::exists(xsens_file("xsens_acc.mat"))) {
    state.SkipWithError("skipped: ../shared/data/imu_tk not found");
    return;
  }
  const auto log =
      plumb::io::read_split_logs({xsens_file("xsens_acc.mat"), xsens_file("xsens_gyro.mat"), ""});
  plumb::calib::AccelCalibrationOptions ao;
  ao.output_units = plumb::AccelUnits::kMetersPerSecond2;
  ao.gravity = 9.81744;
  const auto acc = plumb::calib::calibrate_accel(log, ao);
  plumb::calib::GyroCalibrationOptions go;
  go.choose_model = state.range(0) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(plumb::calib::calibrate_gyro(log, acc, go));
}
BENCHMARK(XsensGyro)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
