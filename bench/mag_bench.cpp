// Speed of the magnetometer calibration.
//   ./build/bench/plumb_bench --benchmark_filter=Mag
// MagFit100k: fit_mag on 100 000 simulated samples (QMC5883L-like: offset ~6000 counts,
// radii 700..1600, 0.5 % noise, 1 % spikes); MagFitAligned100k adds the alignment to the
// accelerometer.

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/sim/mag_simulator.hpp"

namespace {

plumb::sim::MagTumbleRecording recording_100k() {
  plumb::sim::MagTumbleOptions o;
  o.rate_hz = 100.0;
  o.duration_s = 1000.0;  // 100 000 samples
  o.noise = 0.005;
  o.spike_fraction = 0.01;
  o.accel_noise = 0.002;
  o.R_a_m = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return plumb::sim::simulate_mag_tumble(o);
}

void MagFit100k(benchmark::State& state) {
  const auto rec = recording_100k();
  for (auto _ : state) {
    const auto cal = plumb::calib::fit_mag(rec.log.mag_raw, {});
    benchmark::DoNotOptimize(cal.rmse_after_percent);
  }
  state.counters["samples"] = static_cast<double>(rec.log.mag_raw.size());
}
BENCHMARK(MagFit100k)->Unit(benchmark::kMillisecond);

void MagFitAligned100k(benchmark::State& state) {
  const auto rec = recording_100k();
  plumb::calib::MagAlignmentReference ref;
  ref.accel.input_units = ref.accel.output_units = plumb::AccelUnits::kG;
  for (auto _ : state) {
    const auto cal = plumb::calib::calibrate_mag(rec.log, {}, &ref);
    benchmark::DoNotOptimize(cal.rmse_after_percent);
  }
  state.counters["samples"] = static_cast<double>(rec.log.mag_raw.size());
}
BENCHMARK(MagFitAligned100k)->Unit(benchmark::kMillisecond);

}  // namespace
