#include "plumb/sim/warmup_simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"
#include "plumb/io/number_text.hpp"
#include "plumb/sim/random.hpp"

namespace plumb::sim {

// Typical of a MEMS IMU warming from cold: a gyroscope drifting some 0.02 deg/s per kelvin,
// an accelerometer some 1 mg per kelvin, both curving.
WarmupOptions::WarmupOptions() {
  accel_poly << 0.05, 1.0e-2, 2.0e-4, -3.0e-6,  //
      -0.08, -6.0e-3, 1.0e-4, 2.0e-6,           //
      0.12, 8.0e-3, -1.5e-4, -1.0e-6;
  gyro_poly << 2.0e-3, 3.0e-4, 5.0e-6, -1.0e-7,  //
      -1.0e-3, -2.0e-4, 4.0e-6, 8.0e-8,          //
      5.0e-4, 1.5e-4, -6.0e-6, 5.0e-8;
}

bool WarmupOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(rate_hz > 0 && rate_hz <= 1e5)) return bad("the rate must be in (0, 1e5] Hz");
  if (!(duration_s > 0 && duration_s <= 1e6)) return bad("the length must be in (0, 1e6] s");
  if (!(temp_tau_s > 0)) return bad("the warm-up time constant must be positive");
  for (const Eigen::Vector3d* v :
       {&accel_noise_density, &accel_bias_walk, &gyro_noise_density, &gyro_bias_walk})
    if (!(v->minCoeff() >= 0 && v->allFinite())) return bad("noise figures must be >= 0");
  return true;
}

namespace {
Eigen::Vector3d poly(const Eigen::Matrix<double, 3, 4>& c, double d) {
  return c.col(0) + d * (c.col(1) + d * (c.col(2) + d * c.col(3)));
}
}  // namespace

Eigen::Vector3d WarmupOptions::accel_bias(double t_c) const {
  return poly(accel_poly, t_c - poly_ref_c);
}
Eigen::Vector3d WarmupOptions::gyro_bias(double t_c) const {
  return poly(gyro_poly, t_c - poly_ref_c);
}

io::ImuLog simulate_warmup(const WarmupOptions& o) {
  require_valid(o, "warm-up simulation");
  io::ImuLog log;
  log.source = "simulated warm-up";
  log.rate_hz = o.rate_hz;
  log.accel_units = AccelUnits::kMetersPerSecond2;
  log.gyro_units = GyroUnits::kRadPerSecond;
  const auto n = static_cast<std::size_t>(std::floor(o.duration_s * o.rate_hz));
  log.t_s.resize(n);
  log.accel_raw.resize(n);
  log.gyro_raw.resize(n);
  log.temp_c.resize(n);
  std::mt19937_64 aw(o.seed * 13 + 1), ab(o.seed * 13 + 2), gw(o.seed * 13 + 3),
      gb(o.seed * 13 + 4);
  std::normal_distribution<double> nd;
  const double sq = std::sqrt(o.rate_hz);
  Eigen::Vector3d accel_walk = Eigen::Vector3d::Zero(), gyro_walk = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / o.rate_hz;
    const double temp =
        o.temp_end_c + (o.temp_start_c - o.temp_end_c) * std::exp(-t / o.temp_tau_s);
    log.t_s[k] = t;
    log.temp_c[k] = temp;
    log.accel_raw[k] = o.gravity + o.accel_bias(temp) + accel_walk +
                       o.accel_noise_density.cwiseProduct(draw3(nd, aw)) * sq;
    log.gyro_raw[k] =
        o.gyro_bias(temp) + gyro_walk + o.gyro_noise_density.cwiseProduct(draw3(nd, gw)) * sq;
    accel_walk += o.accel_bias_walk.cwiseProduct(draw3(nd, ab)) / sq;
    gyro_walk += o.gyro_bias_walk.cwiseProduct(draw3(nd, gb)) / sq;
  }
  return log;
}

void write_warmup_csv(const WarmupOptions& o, const std::string& path) {
  const io::ImuLog log = simulate_warmup(o);
  std::string text = "t,ax [m/s^2],ay [m/s^2],az [m/s^2],gx [rad/s],gy [rad/s],gz [rad/s],temp\n";
  text.reserve(log.size() * 120);
  char buf[io::kG9Chars];
  auto put = [&](double v, char end) {
    text.append(buf, static_cast<std::size_t>(io::write_g9(buf, v) - buf));
    text += end;
  };
  for (std::size_t k = 0; k < log.size(); ++k) {
    text += fmt::format("{:.6f},", log.t_s[k]);
    for (int a = 0; a < 3; ++a) put(log.accel_raw[k][a], ',');
    for (int a = 0; a < 3; ++a) put(log.gyro_raw[k][a], ',');
    text += fmt::format("{:.4f}\n", log.temp_c[k]);
  }
  io::write_file_atomic(path, text);
}

}  // namespace plumb::sim
