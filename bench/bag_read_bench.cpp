// Reading a bag against reading the same samples as CSV, per sample: read_log (the whole
// log in memory, as calibrate reads it) and open_rows (streamed, as noise reads it). The
// files come from bench/bag_read.sh (an hour at 400 Hz: `plumb simulate-still` as CSV, the
// same rows as a zstd MCAP by tests/bags/make_fixtures.js); without them the cases skip.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"

namespace {

const char* path_of(const char* var) { return std::getenv(var); }

void read_whole(benchmark::State& state, const char* var) {
  const char* path = path_of(var);
  if (!path)
    return state.SkipWithError(
        "set PLUMB_BENCH_CSV and PLUMB_BENCH_MCAP (bench/bag_read.sh) or PLUMB_BENCH_ULOG and "
        "PLUMB_BENCH_ULOG_CSV (bench/ulog_read.sh) or PLUMB_BENCH_DATAFLASH and "
        "PLUMB_BENCH_DATAFLASH_CSV (bench/dataflash_read.sh)");
  std::size_t n = 0;
  for (auto _ : state) {
    const plumb::io::ImuLog log = plumb::io::read_log(path);
    n = log.size();
    benchmark::DoNotOptimize(log.accel_raw.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

void read_rows(benchmark::State& state, const char* var) {
  const char* path = path_of(var);
  if (!path)
    return state.SkipWithError(
        "set PLUMB_BENCH_CSV and PLUMB_BENCH_MCAP (bench/bag_read.sh) or PLUMB_BENCH_ULOG and "
        "PLUMB_BENCH_ULOG_CSV (bench/ulog_read.sh) or PLUMB_BENCH_DATAFLASH and "
        "PLUMB_BENCH_DATAFLASH_CSV (bench/dataflash_read.sh)");
  std::size_t n = 0;
  for (auto _ : state) {
    const auto rows = plumb::io::open_rows(path, {});
    plumb::io::Row row;
    double sum = 0;
    n = 0;
    while (rows->next(row)) {
      sum += row.value[1];
      ++n;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

BENCHMARK_CAPTURE(read_whole, Csv, "PLUMB_BENCH_CSV")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(read_whole, McapZstd, "PLUMB_BENCH_MCAP")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(read_rows, Csv, "PLUMB_BENCH_CSV")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(read_rows, McapZstd, "PLUMB_BENCH_MCAP")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// A PX4 ULog against the same samples as CSV (bench/ulog_read.sh).
BENCHMARK_CAPTURE(read_whole, UlogCsv, "PLUMB_BENCH_ULOG_CSV")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(read_whole, Ulog, "PLUMB_BENCH_ULOG")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(read_rows, UlogCsv, "PLUMB_BENCH_ULOG_CSV")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(read_rows, Ulog, "PLUMB_BENCH_ULOG")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// An ArduPilot DataFlash log against the same samples as CSV (bench/dataflash_read.sh).
BENCHMARK_CAPTURE(read_whole, DataflashCsv, "PLUMB_BENCH_DATAFLASH_CSV")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(read_whole, Dataflash, "PLUMB_BENCH_DATAFLASH")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(read_rows, DataflashCsv, "PLUMB_BENCH_DATAFLASH_CSV")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(read_rows, Dataflash, "PLUMB_BENCH_DATAFLASH")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

}  // namespace
