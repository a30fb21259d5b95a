#include "plumb/formats/kalibr.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "../io/yaml_checks.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"
#include "plumb/io/text_file.hpp"

namespace plumb::formats {
namespace {

// Shortest text that reads back to the same double.
std::string num(double v) { return fmt::format("{}", v); }

std::string row(const Eigen::Matrix3d& m, int r) {
  return fmt::format("[{}, {}, {}]", num(m(r, 0)), num(m(r, 1)), num(m(r, 2)));
}

void matrix_key(std::string& o, const char* key, const Eigen::Matrix3d& m,
                const std::string& comment) {
  o += fmt::format("  {}:    # {}\n", key, comment);
  for (int r = 0; r < 3; ++r) o += fmt::format("    - {}\n", row(m, r));
}

std::string refuse_counts(const std::string& source, const char* sensor) {
  return fmt::format(
      "{}: the {} is calibrated from raw counts, which Kalibr cannot take (its IMU messages are "
      "in m/s^2 and rad/s): publish calibrated values with `plumb apply` and use Kalibr's "
      "'calibrated' IMU model instead",
      source, sensor);
}

}  // namespace

KalibrIntrinsics kalibr_intrinsics(const models::ImuCalibration& file, const std::string& source) {
  if (!file.accelerometer || !file.gyroscope)
    throw InputError(fmt::format(
        "{}: Kalibr's scale-misalignment model needs an accelerometer and a gyroscope block; "
        "this calibration has no {}",
        source, !file.accelerometer ? "accelerometer" : "gyroscope"));
  const auto& acc = file.accelerometer->model;
  const auto& gyr = file.gyroscope->model;
  if (gyr.temperature_compensated())
    throw InputError(fmt::format(
        "{}: Kalibr's IMU model has no temperature term; this calibration's gyroscope bias "
        "follows the temperature: export json, or apply the YAML with plumb apply",
        source));
  if (!acc.linear())
    throw InputError(
        fmt::format(
            "{}: the accelerometer is the {} model, which Kalibr's scale-misalignment model cannot "
            "hold (its model is "
            "T*S*(raw - b)); export json, or apply the calibration to the log",
            source, models::to_string(acc.kind)),
        Remedy::kUseNineParameterModel);
  if (acc.input_units == AccelUnits::kCounts)
    throw InputError(refuse_counts(source, "accelerometer"));
  if (gyr.input_units == GyroUnits::kCounts) throw InputError(refuse_counts(source, "gyroscope"));

  KalibrIntrinsics k;
  // raw_si = k_in·raw, true_si = k_out·T·S·(raw − b)  =>  raw_si = (k_in/k_out)(T·S)⁻¹ true_si
  // + k_in·b.
  const double a_in = accel_factor(acc.input_units, AccelUnits::kMetersPerSecond2);
  const double a_out = accel_factor(acc.output_units, AccelUnits::kMetersPerSecond2);
  k.M_accel = (a_in / a_out) * acc.matrix().inverse();
  // (T·S)⁻¹ is lower-triangular in exact arithmetic; clear the round-off above the diagonal so
  // the file shows Kalibr's structure exactly.
  k.M_accel(0, 1) = k.M_accel(0, 2) = k.M_accel(1, 2) = 0.0;
  k.b_accel = a_in * acc.bias;

  const double g_in = gyro_factor(gyr.input_units, GyroUnits::kRadPerSecond);
  const double g_out = gyro_factor(gyr.output_units, GyroUnits::kRadPerSecond);
  const Eigen::Matrix3d N = (g_in / g_out) * gyr.matrix.inverse();  // = M_gyro·C_gyro_i
  // N = L·Q (L lower-triangular, Q a rotation) <=> Nᵀ = Qᵀ·Lᵀ, a QR factorisation of Nᵀ.
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(N.transpose());
  Eigen::Matrix3d Q = qr.householderQ();
  Eigen::Matrix3d R = qr.matrixQR().triangularView<Eigen::Upper>();
  // Q·D·D·R with D = diag(sign R_ii) makes the diagonal of R positive.
  for (int i = 0; i < 3; ++i)
    if (R(i, i) < 0) {
      Q.col(i) *= -1.0;
      R.row(i) *= -1.0;
    }
  if (Q.determinant() < 0) {
    // A reflected gyro triad: C_gyro_i must stay a rotation, so the sign goes into L's last
    // diagonal element (Q·F·F·R, F = diag(1, 1, −1)).
    Q.col(2) *= -1.0;
    R.row(2) *= -1.0;
  }
  k.M_gyro = R.transpose();
  k.M_gyro(0, 1) = k.M_gyro(0, 2) = k.M_gyro(1, 2) = 0.0;  // +0, not the -0 of a sign flip
  k.C_gyro_i = Q.transpose();
  // raw = M⁻¹·(w_true/g_out + G·a) + b  =>  the measurement's a-term is g_in·M⁻¹·G.
  k.A = g_in * gyr.matrix.inverse() * gyr.g_sensitivity;
  k.b_gyro = g_in * gyr.bias;
  return k;
}

KalibrNoiseFile parse_kalibr_noise(const std::string& text, const std::string& source) {
  io::detail::refuse_aliases(text, source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(
        fmt::format("{}: line {}: not valid YAML: {}", source, e.mark.line + 1, e.msg));
  }
  io::detail::refuse_duplicate_keys(root, source);
  if (root.IsMap() && root["imu0"] && root["imu0"].IsMap()) root = root["imu0"];
  if (!root.IsMap())
    throw InputError(fmt::format("{}: not a Kalibr IMU file (expected a YAML mapping)", source));
  auto number = [&](const char* key) -> std::optional<double> {
    const YAML::Node n = root[key];
    if (!n) return std::nullopt;
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(
          fmt::format("{}: {}: expected a number (line {})", source, key, n.Mark().line + 1));
    }
  };
  KalibrNoiseFile k;
  k.noise.accel_noise_density = number("accelerometer_noise_density");
  k.noise.accel_random_walk = number("accelerometer_random_walk");
  k.noise.gyro_noise_density = number("gyroscope_noise_density");
  k.noise.gyro_random_walk = number("gyroscope_random_walk");
  k.noise.update_rate_hz = number("update_rate");
  if (root["rostopic"]) k.rostopic = root["rostopic"].as<std::string>();
  if (!k.noise.has_noise_figure())
    throw InputError(fmt::format(
        "{}: no noise keys (accelerometer_noise_density, gyroscope_noise_density, ...): not a "
        "Kalibr IMU noise file; write one with `plumb noise STILL_LOG -o imu.yaml`",
        source));
  return k;
}

KalibrNoiseFile read_kalibr_noise(const std::string& path) {
  return parse_kalibr_noise(io::read_text_file(path, io::kMaxSmallFileBytes, "a Kalibr noise file"),
                            path);
}

std::string kalibr_yaml(const models::ImuCalibration& file, const KalibrNoiseFile* noise,
                        const std::string& source) {
  const KalibrIntrinsics k = kalibr_intrinsics(file, source);
  const auto& acc = file.accelerometer->model;
  const auto& gyr = file.gyroscope->model;
  std::string o;
  o += fmt::format("# Kalibr IMU file from the plumb calibration {}\n", source);
  o += fmt::format("# (plumb {}, Kalibr format). Kalibr reads the noise keys, rostopic\n",
                   PLUMB_VERSION);
  o += "# and update_rate (kalibr_calibrate_imu_camera --imu this.yaml); the intrinsics below\n";
  o += "# are in the keys of Kalibr's 'scale-misalignment' IMU model results.\n";
  o += "# Units: Kalibr's IMU messages are in m/s^2 and rad/s; plumb's calibration is in\n";
  o += fmt::format("# accelerometer {} -> {}, gyroscope {} -> {}, converted here.\n",
                   to_string(acc.input_units), to_string(acc.output_units),
                   to_string(gyr.input_units), to_string(gyr.output_units));
  o += "\n";

  struct Key {
    const char* name;
    std::optional<double> value;
    const char* comment;
  };
  const KalibrNoiseFile none;
  const KalibrNoiseFile& n = noise ? *noise : none;
  const Key keys[] = {
      {"accelerometer_noise_density", n.noise.accel_noise_density,
       "[m/s^2/sqrt(Hz)] continuous-time white noise"},
      {"accelerometer_random_walk", n.noise.accel_random_walk,
       "[m/s^3/sqrt(Hz)] continuous-time bias random walk"},
      {"gyroscope_noise_density", n.noise.gyro_noise_density,
       "[rad/s/sqrt(Hz)] continuous-time white noise"},
      {"gyroscope_random_walk", n.noise.gyro_random_walk,
       "[rad/s^2/sqrt(Hz)] continuous-time bias random walk"},
      {"update_rate", n.noise.update_rate_hz, "[Hz]"},
  };
  bool missing = false;
  for (const auto& key : keys) missing = missing || !key.value;
  missing = missing || !n.rostopic;
  if (missing)
    o += "# Noise keys this file lacks are commented out: measure them on a still recording\n"
         "# (plumb noise) and export again with its imu.yaml.\n";
  for (const auto& key : keys) {
    if (key.value)
      o += fmt::format("{}: {}    # {}\n", key.name, num(*key.value), key.comment);
    else
      o += fmt::format("# {}: ?    # {}: unknown, from a noise analysis\n", key.name, key.comment);
  }
  if (n.rostopic)
    o += fmt::format("rostopic: {}\n", *n.rostopic);
  else
    o += "# rostopic: /imu0    # the IMU topic: unknown (the noise analysis's imu.yaml names it)\n";
  o += "\n";

  o += "# Which way the matrices map: Kalibr predicts the MEASUREMENT from the TRUE value\n";
  o += "# (a_true, w_true in the IMU frame i = plumb's calibrated accelerometer frame):\n";
  o += "#   a_meas = M_accel * a_true + b_a                     [m/s^2]\n";
  o += "#   w_meas = M_gyro * C_gyro_i * w_true + A * a + b_g   [rad/s]\n";
  o +=
      "# plumb calibrates the other way (raw -> true), a = T*S*(a_raw - b), w = M*(w_raw - b_g),\n";
  o += "# so M_accel = (T*S)^-1 and M_gyro*C_gyro_i = M^-1 (exact LQ split), in SI units.\n";
  o += "model: scale-misalignment\n";
  o += "accelerometers:\n";
  matrix_key(o, "M", k.M_accel,
             "a_meas = M * a_true + b_a; lower-triangular, [1]; = (T*S)^-1 of plumb");
  o += "gyroscopes:\n";
  matrix_key(o, "M", k.M_gyro,
             "w_meas = M * C_gyro_i * w_true + ...; lower-triangular, [1]; M*C_gyro_i = "
             "M^-1 of plumb");
  matrix_key(o, "A", k.A,
             gyr.g_sensitive()
                 ? "[(rad/s)/(m/s^2)] g-sensitivity: w_meas = ... + A * a; = M^-1 * G of plumb"
                 : "[(rad/s)/(m/s^2)] g-sensitivity: not in this calibration, zero");
  matrix_key(o, "C_gyro_i", k.C_gyro_i,
             "rotation from the IMU (accelerometer) frame into the gyro frame: w_gyro = "
             "C_gyro_i * w_i");
  o += "# Biases: Kalibr estimates them as time-varying splines and stores none. plumb's\n";
  o += "# constant biases, in the measurement's frame:\n";
  o += fmt::format("#   b_a = [{}, {}, {}]    # [m/s^2]\n", num(k.b_accel[0]), num(k.b_accel[1]),
                   num(k.b_accel[2]));
  o += fmt::format("#   b_g = [{}, {}, {}]    # [rad/s]\n", num(k.b_gyro[0]), num(k.b_gyro[1]),
                   num(k.b_gyro[2]));
  return o;
}

}  // namespace plumb::formats
