#include "plumb/formats/ekf_noise.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"

namespace plumb::formats {
namespace {

// A parameter's definition: name, unit, min, max, default (tests/data/autopilot keeps them).
struct Definition {
  const char* name;
  const char* unit;
  double min, max, default_value;
};

constexpr Definition kPx4[4] = {{"EKF2_GYR_NOISE", "rad/s", 0.0001, 0.1, 0.015},
                                {"EKF2_ACC_NOISE", "m/s^2", 0.01, 1.0, 0.35},
                                {"EKF2_GYR_B_NOISE", "rad/s^2", 0.0, 0.01, 0.001},
                                {"EKF2_ACC_B_NOISE", "m/s^3", 0.0, 0.01, 0.003}};
constexpr Definition kArdu[4] = {{"EK3_GYRO_P_NSE", "rad/s", 0.0001, 0.1, 0.015},
                                 {"EK3_ACC_P_NSE", "m/s^2", 0.01, 1.0, 0.35},
                                 {"EK3_GBIAS_P_NSE", "rad/s^2", 0.00001, 0.001, 0.001},
                                 {"EK3_ABIAS_P_NSE", "m/s^3", 0.00001, 0.02, 0.02}};

EkfNoiseParam param(const Definition& d, double figure, const char* figure_name,
                    const char* figure_unit, double rate_hz, bool bound) {
  EkfNoiseParam p;
  p.name = d.name;
  p.unit = d.unit;
  p.min = d.min;
  p.max = d.max;
  p.default_value = d.default_value;
  p.converted = figure * std::sqrt(rate_hz);
  p.value = std::clamp(p.converted, d.min, d.max);
  p.clamped = p.value != p.converted;
  p.upper_bound = bound;
  p.from = fmt::format("{} = {:.4g} {}{} * sqrt({:.6g} Hz)", figure_name, figure, figure_unit,
                       bound ? " (an upper bound)" : "", rate_hz);
  return p;
}

EkfNoise convert(const models::MeasuredImuNoise& n, double dt, const Definition (&defs)[4],
                 std::string filter) {
  if (!(dt > 0)) throw InputError("the EKF prediction period must be positive");
  if (!n.accel && !n.gyro)
    throw InputError("no accelerometer or gyroscope noise was measured to convert");
  EkfNoise e;
  e.filter = std::move(filter);
  e.prediction_hz = 1.0 / dt;
  auto bound = [](const models::TriadNoise& t) {
    return std::any_of(t.begin(), t.end(), [](const auto& a) { return a.random_walk_is_bound; });
  };
  if (n.gyro) {
    e.params.push_back(param(defs[0], models::worst_noise_density(*n.gyro), "N", "rad/s/sqrt(Hz)",
                             e.prediction_hz, false));
  }
  if (n.accel)
    e.params.push_back(param(defs[1], models::worst_noise_density(*n.accel), "N", "m/s^2/sqrt(Hz)",
                             e.prediction_hz, false));
  if (n.gyro)
    e.params.push_back(param(defs[2], models::worst_random_walk(*n.gyro), "K", "rad/s^2/sqrt(Hz)",
                             e.prediction_hz, bound(*n.gyro)));
  if (n.accel)
    e.params.push_back(param(defs[3], models::worst_random_walk(*n.accel), "K", "m/s^3/sqrt(Hz)",
                             e.prediction_hz, bound(*n.accel)));
  return e;
}

}  // namespace

EkfNoise px4_ekf2_noise(const models::MeasuredImuNoise& noise, double predict_period_s) {
  return convert(noise, predict_period_s, kPx4, "PX4 EKF2");
}

EkfNoise ardupilot_ekf3_noise(const models::MeasuredImuNoise& noise, double step_s) {
  return convert(noise, step_s, kArdu, "ArduPilot EKF3");
}

std::vector<AutopilotParam> params_of(const EkfNoise& e) {
  std::vector<AutopilotParam> out;
  for (const auto& p : e.params) out.push_back({p.name, p.value, false});
  return out;
}

std::vector<std::string> ekf_noise_notes(const EkfNoise& e) {
  std::vector<std::string> out;
  out.push_back(fmt::format(
      "{} IMU noise at a {:.6g} Hz prediction rate: sigma = N*sqrt(rate), q = K*sqrt(rate) "
      "(the largest axis); bench figures are lower bounds, vibration in flight adds",
      e.filter, e.prediction_hz));
  for (const auto& p : e.params) {
    std::string line = fmt::format("{} = {:.4g} {} from {}", p.name, p.value, p.unit, p.from);
    if (p.clamped)
      line += fmt::format("; clamped from {:.4g} to the range {} .. {}", p.converted, p.min, p.max);
    line += fmt::format("; default {}", p.default_value);
    out.push_back(line);
  }
  return out;
}

}  // namespace plumb::formats
