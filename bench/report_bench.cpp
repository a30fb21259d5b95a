// Speed of the HTML report on a one-hour log.
//   ./build/bench/plumb_bench --benchmark_filter=Report
// ReportCalibrate1h: calibration_report + render_html for a simulated one-hour protocol
// recording at 100 Hz (600 poses, 360 000 samples, accelerometer and gyroscope calibrated
// once outside the loop) plus a one-hour magnetometer tumble at 100 Hz.
// ReportNoise1h: the envelopes of a one-hour, 200 Hz, 6-axis still recording fed sample by
// sample (what `plumb noise --report` adds to the streaming), then noise_report + render_html.
// Counters: html_bytes, the size of the page.

#include <benchmark/benchmark.h>

#include <random>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/html_report.hpp"
#include "plumb/sim/mag_simulator.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace {

struct OneHour {
  plumb::io::ImuLog log;
  plumb::calib::AccelCalibration accel;
  plumb::calib::GyroCalibration gyro;
  plumb::calib::MagCalibration mag;
};

const OneHour& one_hour() {
  static const OneHour h = [] {
    OneHour r;
    plumb::sim::ProtocolOptions o;
    o.rate_hz = 100;
    o.still_start_s = 30;
    o.poses = 600;  // 30 s + 599 × (4 s hold + 2 s move) ≈ 1 h
    o.accel.scale << 1.0064, 0.9969, 0.9937;
    o.accel.bias << 0.0009, -0.0052, 0.0136;
    o.accel_noise_density = 150e-6;
    o.gyro_noise_density = 1e-4;
    r.log = plumb::sim::simulate_protocol(o).log;
    r.accel = plumb::calib::calibrate_accel(r.log, {});
    r.gyro = plumb::calib::calibrate_gyro(r.log, r.accel, {});
    plumb::sim::MagTumbleOptions mo;
    mo.rate_hz = 100;
    mo.duration_s = 3600;
    mo.noise = 0.005;
    const auto tumble = plumb::sim::simulate_mag_tumble(mo);
    r.log.mag_t_s = tumble.log.mag_t_s;
    r.log.mag_raw = tumble.log.mag_raw;
    r.mag = plumb::calib::fit_mag(r.log.mag_raw, {});
    return r;
  }();
  return h;
}

void ReportCalibrate1h(benchmark::State& state) {
  const OneHour& h = one_hour();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto data = plumb::report::calibration_report(h.log, &h.accel, &h.gyro, &h.mag, {});
    const std::string html = plumb::report::render_html(data);
    bytes = html.size();
    benchmark::DoNotOptimize(html.data());
  }
  state.counters["samples"] = static_cast<double>(h.log.size() + h.log.mag_raw.size());
  state.counters["poses"] = static_cast<double>(h.accel.poses.size());
  state.counters["html_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(ReportCalibrate1h)->Unit(benchmark::kMillisecond);

void ReportNoise1h(benchmark::State& state) {
  // The curves of a short recording stand in for the analysis; the cost measured is the
  // per-sample envelopes and the page.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  plumb::noise::AllanAccumulator acc(6);
  double v[6];
  for (int i = 0; i < 100000; ++i) {
    for (double& c : v) c = nd(rng);
    acc.add(v);
  }
  plumb::noise::NoiseAnalysis a;
  a.source = "still_1h.csv";
  a.rate_hz = 200;
  a.samples = 720000;
  a.duration_s = 3600;
  a.axes = plumb::noise::analyze_channels(
      acc, 200, {"accel x", "accel y", "accel z", "gyro x", "gyro y", "gyro z"},
      {false, false, false, true, true, true});
  std::size_t bytes = 0;
  for (auto _ : state) {
    plumb::report::StreamedTraces traces;
    for (std::size_t i = 0; i < a.samples; ++i) {
      for (double& c : v) c = 0.01 * static_cast<double>(i % 97);
      traces.add(i, v, 6);
    }
    const std::string html =
        plumb::report::render_html(plumb::report::noise_report(a, {}, &traces));
    bytes = html.size();
    benchmark::DoNotOptimize(html.data());
  }
  state.counters["html_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(ReportNoise1h)->Unit(benchmark::kMillisecond);

}  // namespace
