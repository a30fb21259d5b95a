#include "plumb/models/noise_model.hpp"

#include <algorithm>

namespace plumb::models {

double worst_noise_density(const TriadNoise& axes) {
  double w = 0;
  for (const auto& a : axes) w = std::max(w, a.noise_density);
  return w;
}

double worst_random_walk(const TriadNoise& axes) {
  double w = 0;
  for (const auto& a : axes) w = std::max(w, a.random_walk);
  return w;
}

ImuNoiseModel MeasuredImuNoise::model() const {
  ImuNoiseModel m;
  if (accel) {
    m.accel_noise_density = worst_noise_density(*accel);
    m.accel_random_walk = worst_random_walk(*accel);
  }
  if (gyro) {
    m.gyro_noise_density = worst_noise_density(*gyro);
    m.gyro_random_walk = worst_random_walk(*gyro);
  }
  m.update_rate_hz = update_rate_hz;
  return m;
}

}  // namespace plumb::models
