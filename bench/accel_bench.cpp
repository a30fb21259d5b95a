// Speed of log loading and of the accelerometer and gyroscope calibrations.
//   ./build/bench/plumb_bench --benchmark_filter=.
// LoadCsv reports MB/s over a generated 100 MB log (7 columns, ~1.4 M rows); the XSens
// benchmarks need ../shared/data and are skipped (with a message) without it.

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/accel_model_choice.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/sim/random.hpp"

namespace {

std::string make_log(std::size_t target_bytes) {
  const auto path = (std::filesystem::temp_directory_path() / "plumb_bench_100mb.csv").string();
  if (std::filesystem::exists(path) && std::filesystem::file_size(path) >= target_bytes)
    return path;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("t,ax,ay,az,gx,gy,gz\n", f);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd;
  std::size_t bytes = 0;
  for (std::size_t i = 0; bytes < target_bytes; ++i) {
    const std::string line = fmt::format(
        "{:.6f},{:.6f},{:.6f},{:.6f},{:.5f},{:.5f},{:.5f}\n", i * 0.0025, 0.01 * nd(rng),
        0.01 * nd(rng), 1 + 0.01 * nd(rng), 0.1 * nd(rng), 0.1 * nd(rng), 0.1 * nd(rng));
    std::fputs(line.c_str(), f);
    bytes += line.size();
  }
  std::fclose(f);
  return path;
}

void LoadCsv100MB(benchmark::State& state) {
  const std::string path = make_log(100u << 20);
  const auto size = std::filesystem::file_size(path);
  std::size_t rows = 0;
  for (auto _ : state) {
    const auto log = plumb::io::read_log(path);
    rows = log.size();
    benchmark::DoNotOptimize(log.accel_raw.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
  state.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(LoadCsv100MB)->Unit(benchmark::kMillisecond)->Iterations(3);

std::string xsens(const char* name) {
  return (std::filesystem::path(PLUMB_SHARED_DATA) / "imu_tk" / name).string();
}

// What `plumb calibrate --accel xsens_acc.mat --gyro xsens_gyro.mat` does, without and with
// the gyroscope (imu_tk: ~0.8 s for both).
void XsensCalibrate(benchmark::State& state, bool with_gyro) {
  if (!std::filesystem::exists(xsens("xsens_acc.mat"))) {
    state.SkipWithError("skipped: ../shared/data/imu_tk not found");
    return;
  }
  for (auto _ : state) {
    const auto log =
        plumb::io::read_split_logs({xsens("xsens_acc.mat"), xsens("xsens_gyro.mat"), ""});
    plumb::calib::AccelCalibrationOptions o;
    o.output_units = plumb::AccelUnits::kMetersPerSecond2;
    o.gravity = 9.81744;
    const auto acc = plumb::calib::calibrate_accel(log, o);
    benchmark::DoNotOptimize(acc.fit.rmse_after);
    if (with_gyro) {
      const auto gyr = plumb::calib::calibrate_gyro(log, acc, {});
      benchmark::DoNotOptimize(gyr.rms_after_deg);
    }
  }
}
void XsensLoadAndCalibrateAccel(benchmark::State& state) { XsensCalibrate(state, false); }
void XsensLoadAndCalibrateAccelGyro(benchmark::State& state) { XsensCalibrate(state, true); }
// Opening one of those files: the layout decided from its first 256 lines (what each of the
// split reads does before its rows).
void XsensOpenLog(benchmark::State& state) {
  if (!std::filesystem::exists(xsens("xsens_gyro.mat"))) {
    state.SkipWithError("skipped: ../shared/data/imu_tk not found");
    return;
  }
  for (auto _ : state) {
    plumb::io::LogReader reader(xsens("xsens_gyro.mat"), {});
    benchmark::DoNotOptimize(reader.layout().roles.size());
  }
}
BENCHMARK(XsensOpenLog)->Unit(benchmark::kMicrosecond);
BENCHMARK(XsensLoadAndCalibrateAccel)->Unit(benchmark::kMillisecond);
BENCHMARK(XsensLoadAndCalibrateAccelGyro)->Unit(benchmark::kMillisecond);

}  // namespace

// The model choice on pose means alone (no log): every candidate fitted, then refitted once
// per pose left out. Its cost grows as poses² (N refits of N terms).
void ChooseAccelModel(benchmark::State& state) {
  using plumb::models::AccelModelKind;
  const int n = static_cast<int>(state.range(0));
  plumb::models::AccelModel truth;
  truth.scale << 1.0064, 0.9969, 0.9937;
  truth.bias << 0.0009, -0.0052, 0.0136;
  truth.nonorthogonality << -0.0156, 0.0531, 0.0034;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd;
  std::vector<plumb::detect::StillPose> poses(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = plumb::sim::draw3(nd, rng).normalized();
    auto& p = poses[static_cast<std::size_t>(i)];
    p.accel_mean_raw = truth.invert(u, plumb::kNoTemperature) + 1e-4 * plumb::sim::draw3(nd, rng);
    p.accel_cov_raw = Eigen::Matrix3d::Identity() * 1e-6;
    p.sample_count = 300;
    p.temp_mean_c = 25.0 + 10.0 * i / n;
  }
  plumb::calib::AccelFitOptions o;
  o.input_units = o.output_units = plumb::AccelUnits::kG;
  for (auto _ : state) {
    const auto choice = plumb::calib::choose_accel_model(poses, o);
    benchmark::DoNotOptimize(choice.chosen);
  }
  state.SetComplexityN(n);
}
BENCHMARK(ChooseAccelModel)->Arg(24)->Arg(40)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);
