// plumb simulate: a protocol recording from known error models, and its truth file.

#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/sim/dataflash_writer.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::cli {
namespace {

struct SimulateArgs {
  std::string output, truth;
  std::uint64_t seed = 1;
  int poses = 24;
  double rate_hz = 100;
  double still_start_s = 30, hold_s = 4, move_s = 2;
  std::string units = "counts";
  double acc_noise = 150e-6;  // g/sqrt(Hz), a typical MEMS part
  double gyro_noise = 0.005;  // deg/s/sqrt(Hz)
  double acc_walk = 1e-5, gyro_walk = 1e-4;
  double jitter = 0;
  std::string acc_effect = "none";  // an extended accelerometer effect
  double gyro_temp = 0;             // gyro bias drift [deg/s per K]
  bool shuffle = false;
  double hold_spread_s = 0;
  int slow_turns = 0;
  std::string slow_turn_up = "-z", avoid_up, turn_via;
  double slow_turn_dps = 15;
  double avoid_deg = 60;
  bool quiet = false;
};

// "+x", "-z", "x": a body axis, signed.
Eigen::Vector3d body_axis(const std::string& s) {
  const bool minus = !s.empty() && s[0] == '-';
  const char c = s.empty() ? ' ' : s.back();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[c - 'x'] = minus ? -1.0 : 1.0;
  return v;
}

const std::vector<std::string> kAxes = {"+x", "-x", "+y", "-y", "+z", "-z", "x", "y", "z"};

void run(const SimulateArgs& a) {
  std::vector<io::OutputPath> outputs = {{"the recording", a.output}};
  if (!a.truth.empty()) outputs.push_back({"the truth", a.truth});
  check_files({}, outputs);
  sim::ProtocolOptions o;
  o.seed = a.seed;
  o.poses = a.poses;
  o.rate_hz = a.rate_hz;
  o.still_start_s = a.still_start_s;
  o.hold_s = a.hold_s;
  o.move_s = a.move_s;
  o.timestamp_jitter = a.jitter;
  // A plausible cheap MEMS part: ±2 g at 16384 LSB/g and ±250 deg/s at 131 LSB/(deg/s),
  // with percent-level scale errors, a few mrad of non-orthogonality and misalignment.
  auto& acc = o.accel;
  acc.output_units = AccelUnits::kG;
  acc.nonorthogonality << -0.0156, 0.0531, 0.0034;
  auto& gyr = o.gyro;
  gyr.output_units = GyroUnits::kDegPerSecond;
  Eigen::Matrix3d Mg;
  Mg << 1.012, 0.004, -0.011, -0.006, 0.991, 0.008, 0.015, -0.003, 1.005;
  if (a.units == "counts") {
    acc.input_units = AccelUnits::kCounts;
    acc.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) / 16384.0;
    acc.bias << 15, -85, 223;
    gyr.input_units = GyroUnits::kCounts;
    gyr.matrix = Mg / 131.0;
    gyr.bias << -427.5, 147.9, -80.7;
    o.quantize = true;
  } else {
    acc.input_units = AccelUnits::kG;
    acc.scale << 1.0064, 0.9969, 0.9937;
    acc.bias << 0.0009, -0.0052, 0.0136;
    gyr.input_units = GyroUnits::kDegPerSecond;
    gyr.matrix = Mg;
    gyr.bias << 1.2, -0.4, 0.6;
  }
  // Typical sizes of the extended effects: 0.3 % of the reading at 1 g, a 0.2 % scale step
  // across zero, 0.5 mg and 200 ppm per K through a 12 K warm-up.
  if (a.acc_effect != "none") {
    acc.kind = *models::parse_accel_model_kind(a.acc_effect);  // checked by CLI11
    acc.quadratic << 0.003, -0.002, 0.004;
    acc.asymmetry << 0.002, -0.003, 0.0015;
    acc.reference_temp_c = 30.0;
    // 0.5 mg/K, in input units (the scale is g per input unit).
    acc.bias_temp = Eigen::Vector3d(0.5e-3, -0.4e-3, 0.6e-3).cwiseQuotient(acc.scale);
    acc.scale_temp << 2e-4, -1.5e-4, 1e-4;
  }
  if (a.gyro_temp != 0) {
    gyr.reference_temp_c = 30.0;
    gyr.bias_temp = Eigen::Vector3d(1.0, -0.6, 0.8) * a.gyro_temp / gyr.matrix.diagonal().mean() /
                    (gyr.output_units == GyroUnits::kDegPerSecond ? 1.0 : kDegPerRad);
  }
  if (acc.needs_temperature() || a.gyro_temp != 0) {
    o.temp_start_c = 22.0;
    o.temp_end_c = 34.0;
    o.temp_tau_s = 60.0;
  }
  o.shuffle_poses = a.shuffle;
  o.hold_spread_s = a.hold_spread_s;
  o.slow_turn_poses = a.slow_turns;
  o.slow_turn_up = body_axis(a.slow_turn_up);
  o.slow_turn_dps = a.slow_turn_dps;
  if (!a.avoid_up.empty()) o.avoid_up = body_axis(a.avoid_up);
  o.avoid_deg = a.avoid_deg;
  if (!a.turn_via.empty()) o.turn_via_up = body_axis(a.turn_via);
  o.accel_noise_density = a.acc_noise;
  o.accel_bias_walk = a.acc_walk;
  o.gyro_noise_density = a.gyro_noise;
  o.gyro_bias_walk = a.gyro_walk;
  const auto rec = sim::simulate_protocol(o);
  if (sim::is_dataflash_name(a.output))
    sim::write_log_dataflash(rec.log, a.output);
  else
    sim::write_log_csv(rec.log, a.output);
  note(a.quiet, fmt::format("wrote {} ({} samples, {} poses, {:.1f} s)", a.output, rec.log.size(),
                            rec.holds.size(), rec.log.duration_s()));
  if (!a.truth.empty()) {
    models::ImuCalibration truth;
    truth.generator = fmt::format("plumb {} simulate --seed {}", PLUMB_VERSION, a.seed);
    truth.accelerometer.emplace().model = acc;
    truth.gyroscope.emplace().model = gyr;
    io::write_file_atomic(a.truth, io::to_yaml(truth), {a.output});
    note(a.quiet, fmt::format("wrote {} (the true models)", a.truth));
  }
}

}  // namespace

void add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* sub = app.add_subcommand("simulate", "Simulate a calibration recording from known models");
  sub->add_option(
         "-o,--output", a->output,
         "Recording to write (CSV; a .bin name: an ArduPilot DataFlash log in m/s^2 and rad/s)")
      ->required();
  sub->add_option("--truth", a->truth, "Write the true models as a calibration file");
  sub->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  sub->add_option("--poses", a->poses, "Still poses, the still start included")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  sub->add_option("--rate", a->rate_hz, "Sampling rate [Hz]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--still-start", a->still_start_s, "Still start [s]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--hold", a->hold_s, "Hold of each pose [s]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--move", a->move_s, "Each rotation between poses [s]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--units", a->units, "Raw units: counts (MPU-6050-like) or physical (g, deg/s)")
      ->capture_default_str()
      ->check(CLI::IsMember({"counts", "physical"}));
  sub->add_option("--acc-noise", a->acc_noise, "Accel white noise [g/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--acc-walk", a->acc_walk, "Accel bias random walk [g/s/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--gyro-noise", a->gyro_noise, "Gyro white noise [deg/s/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--gyro-walk", a->gyro_walk, "Gyro bias random walk [deg/s^2/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--jitter", a->jitter, "Timestamp jitter, fraction of a period")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.49));
  sub->add_option("--acc-effect", a->acc_effect,
                  "An extended accelerometer effect of typical size: none, quadratic (0.3 % at "
                  "1 g), asymmetric (0.2 %), temperature (0.5 mg/K, 200 ppm/K; a 22-34 degC "
                  "warm-up and a temperature column)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "quadratic", "asymmetric", "temperature"}));
  sub->add_option("--gyro-temp", a->gyro_temp,
                  "Gyro bias drift with temperature [deg/s per K] (adds the warm-up)")
      ->capture_default_str()
      ->check(CLI::Range(-1.0, 1.0));
  sub->add_flag("--shuffle", a->shuffle,
                "Visit the poses in a random order (default: a spiral, whose direction drifts "
                "steadily)");
  sub->add_option("--hold-spread", a->hold_spread_s,
                  "Each hold lasts --hold plus or minus this, drawn uniformly [s]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--slow-turns", a->slow_turns,
                  "The last N poses (those nearest --slow-turn-up) are reached by slow turns")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  sub->add_option("--slow-turn-up", a->slow_turn_up, "The up axis the slow-turn poses are near")
      ->capture_default_str()
      ->check(CLI::IsMember(kAxes));
  sub->add_option("--slow-turn-rate", a->slow_turn_dps, "Peak body rate of a slow turn [deg/s]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--avoid-up", a->avoid_up,
                  "Leave out the poses with this axis within --avoid-deg of up (e.g. +x)")
      ->check(CLI::IsMember(kAxes));
  sub->add_option("--avoid-deg", a->avoid_deg, "See --avoid-up [deg]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 180.0));
  sub->add_option("--turn-via", a->turn_via,
                  "Every move turns slowly through this axis up, never held there (e.g. +x)")
      ->check(CLI::IsMember(kAxes));
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
