// The tracking filter: its speed (samples a second on one core) and
// its gyroscope-bias error side by side with a plain Mahony-style complementary filter run on
// the same simulations (tests/track/track_truth.hpp: hand motion between still poses, bias
// random walk, calibration biases off by a draw from the prior).
//   ./build/bench/plumb_bench --benchmark_filter=Track
// TrackVsMahony's counters: filter_err_dps and mahony_err_dps are the RMS gyro-bias errors
// after convergence over 20 seeds [deg/s], ratio = mahony / filter.

#include <benchmark/benchmark.h>

#include <cmath>

#include "plumb/core/rotation.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/track/tracker.hpp"
#include "track/track_truth.hpp"

namespace {

using plumb::kDegPerRad;

// Mahony's explicit complementary filter with integral feedback: the gravity direction's
// misfit e = â × â_pred drives the rate correction (k_p) and the bias (k_i).
struct Mahony {
  double kp = 1.0, ki = 0.02;  // [1/s], [1/s²] tuned on these simulations (see docs/track.md)
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  bool started = false;
  double t_last = 0.0;

  void add(double t, const Eigen::Vector3d& a, const Eigen::Vector3d& w) {
    if (!started) {
      q = Eigen::Quaterniond::FromTwoVectors(a, Eigen::Vector3d::UnitZ());
      started = true;
      t_last = t;
      return;
    }
    const double h = t - t_last;
    t_last = t;
    const Eigen::Vector3d up_pred = q.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d e = a.normalized().cross(up_pred);
    bias -= ki * e * h;
    const Eigen::Vector3d omega = w - bias + kp * e;
    q = (q * plumb::exp_so3_quaternion(omega * h)).normalized();
  }
};

struct Errors {
  double filter2 = 0, mahony2 = 0;
  std::size_t n = 0;
};

void compare_on(std::uint64_t seed, Errors& err) {
  plumb::test::TruthSetup s;
  s.seed = seed;
  const auto p = plumb::test::protocol_of(s);
  const auto rec = plumb::sim::simulate_protocol(p);
  const auto cal = plumb::test::identity_calibration();
  plumb::track::Tracker tracker(cal, s.options);
  Mahony mahony;
  const auto& log = rec.log;
  const double converged = s.still_start_s + 3 * (s.hold_s + s.move_s);
  for (std::size_t k = 0; k < log.size(); ++k) {
    tracker.add(log.t_s[k], log.accel_raw[k], log.gyro_raw[k], plumb::kNoTemperature);
    mahony.add(log.t_s[k], log.accel_raw[k], log.gyro_raw[k]);  // identity model, g and rad/s
    if (log.t_s[k] < converged || k % 10 != 0) continue;
    const Eigen::Vector3d truth = p.gyro.bias + rec.truth_gyro_walk[k];
    err.filter2 += (tracker.nominal().gyro_bias - truth).squaredNorm();
    err.mahony2 += (mahony.bias - truth).squaredNorm();
    ++err.n;
  }
}

void TrackVsMahony(benchmark::State& state) {
  Errors err;
  for (auto _ : state) {
    err = Errors{};
    for (std::uint64_t seed = 1; seed <= 20; ++seed) compare_on(seed, err);
  }
  const double f = std::sqrt(err.filter2 / err.n) * kDegPerRad;
  const double m = std::sqrt(err.mahony2 / err.n) * kDegPerRad;
  state.counters["filter_err_dps"] = f;
  state.counters["mahony_err_dps"] = m;
  state.counters["ratio"] = m / f;
}
BENCHMARK(TrackVsMahony)->Unit(benchmark::kMillisecond)->Iterations(1);

// Samples a second through Tracker::add (calibration applied, nominal propagation every
// sample, covariance and updates once a 50 ms block) on a 200 Hz recording.
void TrackThroughput(benchmark::State& state) {
  plumb::test::TruthSetup s;
  s.rate_hz = 200.0;
  s.poses = 24;
  const auto rec = plumb::sim::simulate_protocol(plumb::test::protocol_of(s));
  const auto cal = plumb::test::identity_calibration();
  const auto& log = rec.log;
  std::size_t samples = 0;
  for (auto _ : state) {
    plumb::track::Tracker tracker(cal, s.options);
    for (std::size_t k = 0; k < log.size(); ++k)
      tracker.add(log.t_s[k], log.accel_raw[k], log.gyro_raw[k], plumb::kNoTemperature);
    benchmark::DoNotOptimize(tracker.nominal());
    samples += log.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
}
BENCHMARK(TrackThroughput)->Unit(benchmark::kMillisecond);

}  // namespace
