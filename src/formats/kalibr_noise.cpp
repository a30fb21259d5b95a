#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/formats/kalibr.hpp"
#include "plumb/io/calibration_file.hpp"

namespace plumb::formats {

namespace {

void sensor_block(std::string& out, const char* title, const char* key, const char* unit_density,
                  const char* unit_walk, const char* unit, const models::TriadNoise& a,
                  double rate) {
  const double nd = models::worst_noise_density(a), rw = models::worst_random_walk(a);
  const bool bound = std::any_of(a.begin(), a.end(),
                                 [](const models::AxisNoise& x) { return x.random_walk_is_bound; });
  out += fmt::format("# {}: largest of the three axes (x, y, z below)\n", title);
  out += fmt::format("{}_noise_density: {:.6e}  # [{}] continuous-time white noise\n", key, nd,
                     unit_density);
  out += fmt::format("{}_random_walk: {:.6e}  # [{}] continuous-time bias random walk{}\n", key, rw,
                     unit_walk, bound ? " (upper bound: not resolved by the record)" : "");
  out += fmt::format(
      "#   discrete at {:g} Hz: white sigma_d = {:.6e} [{}] per sample, bias step "
      "sigma_bd = {:.6e} [{}] per sample\n",
      rate, nd * std::sqrt(rate), unit, rw / std::sqrt(rate), unit);
  const char* names = "xyz";
  for (int i = 0; i < 3; ++i)
    out += fmt::format(
        "#   {}: noise_density {:.6e} [{}], random_walk {:.6e} [{}]{}, sigma_d {:.6e} [{}], "
        "sigma_bd {:.6e} [{}], bias_instability {:.6e} [{}]\n",
        names[i], a[i].noise_density, unit_density, a[i].random_walk, unit_walk,
        a[i].random_walk_is_bound ? " (bound)" : "", a[i].noise_density * std::sqrt(rate), unit,
        a[i].random_walk / std::sqrt(rate), unit, a[i].bias_instability, unit);
  out += "\n";
}

}  // namespace

std::string to_kalibr_yaml(const KalibrImuNoise& file) {
  const models::MeasuredImuNoise& noise = file.noise;
  std::string out;
  for (const auto& line : file.header_comments) out += "# " + line + "\n";
  out +=
      "# Kalibr IMU noise file (kalibr_calibrate_imu_camera --imu). Continuous-time figures;\n"
      "# discrete-time per-sample sigmas: sigma_d = noise_density * sqrt(update_rate),\n"
      "# sigma_bd = random_walk / sqrt(update_rate).\n\n";
  if (noise.accel)
    sensor_block(out, "Accelerometers", "accelerometer", "m/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)",
                 "m/s^2", *noise.accel, noise.update_rate_hz);
  else
    out += "# no accelerometer in the log: accelerometer_* keys left out\n\n";
  if (noise.gyro)
    sensor_block(out, "Gyroscopes", "gyroscope", "rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)", "rad/s",
                 *noise.gyro, noise.update_rate_hz);
  else
    out += "# no gyroscope in the log: gyroscope_* keys left out\n\n";
  out += fmt::format("rostopic: {}  # the IMU topic\n", file.rostopic);
  out += fmt::format("update_rate: {:.4f}  # [Hz] for the discretization of the values above\n",
                     noise.update_rate_hz);
  return out;
}

void write_kalibr_yaml(const std::string& path, const KalibrImuNoise& noise,
                       const std::vector<std::string>& inputs) {
  io::write_file_atomic(path, to_kalibr_yaml(noise), inputs);
}

}  // namespace plumb::formats
