// Speed of the streamed I/O paths.
//   ./build/bench/plumb_bench --benchmark_filter='Io|Allan|Apply'
// IoParseCsv: LogReader over a simulated 10-minute, 200 Hz, 6-axis still log in m/s² and
// rad/s (120 000 rows of `plumb simulate-still`'s CSV); bytes_per_second is the ingest rate.
// AllanStreaming/N: StreamingAllan on N six-channel samples, curves included (the work of
// `plumb noise` after the parse); items_per_second is samples per second.
// ApplyRows: apply_calibration on a 10-minute log in raw counts (16384 LSB/g, 131 LSB/(°/s)),
// written to a temporary file; items_per_second is rows per second.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "plumb/io/corrected_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/noise/allan.hpp"
#include "plumb/sim/still_simulator.hpp"

namespace {

namespace fs = std::filesystem;

// A simulated still log, written once per process.
const std::string& still_log(bool counts) {
  static const auto make = [](bool in_counts) {
    const fs::path dir = fs::temp_directory_path() / "plumb_io_bench";
    fs::create_directories(dir);
    const std::string path = (dir / (in_counts ? "still_counts.csv" : "still_si.csv")).string();
    plumb::sim::StillOptions o;
    o.duration_s = 600;
    if (in_counts) {
      o.accel_units = plumb::AccelUnits::kG;
      o.gyro_units = plumb::GyroUnits::kDegPerSecond;
      o.accel_mean = {0, 0, 1};
      o.accel_noise_density.setConstant(150e-6);
      o.gyro_noise_density.setConstant(0.01);
      o.accel_counts_per_unit = 16384;
      o.gyro_counts_per_unit = 131;
    }
    plumb::sim::write_still_csv(o, path);
    return path;
  };
  static const std::string si = make(false), raw = make(true);
  return counts ? raw : si;
}

void IoParseCsv(benchmark::State& state) {
  const std::string& path = still_log(false);
  std::size_t rows = 0;
  double sink = 0;
  for (auto _ : state) {
    plumb::io::LogReader reader(path, {});
    plumb::io::Row row;
    while (reader.next(row)) {
      sink += row.value[1];
      ++rows;
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetBytesProcessed(static_cast<std::int64_t>(fs::file_size(path)) *
                          static_cast<std::int64_t>(state.iterations()));
  state.counters["rows"] = static_cast<double>(rows) / static_cast<double>(state.iterations());
}
BENCHMARK(IoParseCsv)->Unit(benchmark::kMillisecond);

void AllanStreaming(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<double> samples(6 * 65536);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd;
  for (double& x : samples) x = nd(rng);
  for (auto _ : state) {
    plumb::noise::StreamingAllan acc(6, 10);
    for (std::size_t i = 0; i < n; ++i) acc.add(&samples[6 * (i & 65535)]);
    benchmark::DoNotOptimize(acc.compute(200.0));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(n) *
                          static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(AllanStreaming)->Arg(1 << 20)->Arg(1 << 22)->Unit(benchmark::kMillisecond);

void ApplyRows(benchmark::State& state) {
  const std::string& path = still_log(true);
  plumb::models::ImuCalibration cal;
  plumb::models::AccelBlock a;
  a.model.input_units = plumb::AccelUnits::kCounts;
  a.model.output_units = plumb::AccelUnits::kG;
  a.model.scale << 1.0064 / 16384, 0.9969 / 16384, 0.9937 / 16384;
  a.model.nonorthogonality << -0.0156, 0.0531, 0.0034;
  a.model.bias << 15, -85, 220;
  cal.accelerometer = a;
  plumb::models::GyroBlock g;
  g.model.input_units = plumb::GyroUnits::kCounts;
  g.model.output_units = plumb::GyroUnits::kDegPerSecond;
  g.model.matrix << 1.01, 0.002, 0, -0.003, 0.99, 0.001, 0, 0.004, 1.02;
  g.model.matrix /= 131;
  g.model.bias << 13, -26, 39;
  cal.gyroscope = g;
  const std::string out = (fs::temp_directory_path() / "plumb_io_bench" / "out.csv").string();
  std::uint64_t rows = 0;
  for (auto _ : state) rows += plumb::io::apply_calibration(cal, path, out).rows;
  fs::remove(out);
  state.SetItemsProcessed(static_cast<std::int64_t>(rows));
  state.SetBytesProcessed(static_cast<std::int64_t>(fs::file_size(path)) *
                          static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(ApplyRows)->Unit(benchmark::kMillisecond);

}  // namespace
