// plumb noise: Allan deviation and noise terms of a still recording, Kalibr's imu.yaml.
// plumb simulate-still: a still recording with known noise, streamed to a file.

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/formats/ekf_noise.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/report/adev_plot.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/sim/still_simulator.hpp"
#include "registry_flags.hpp"
#include "report_output.hpp"

namespace plumb::cli {
namespace {

struct NoiseArgs {
  LogArgs log;
  /// The registry's options (plumb/options/option_registry.hpp), shared with Python; the
  /// analysis' read options are log.read.
  options::NoiseSettings settings;
  // Only the CLI has these: the files it writes, its progress bar, -q and the JSON summary.
  std::string output, csv, plot;
  std::string px4, ardupilot;  // EKF noise parameter files
  bool progress = false, quiet = false;
  bool json = false;  // the summary as JSON on stdout (run_summary.hpp), no text
  ReportOutput report;
};

// One log with every column, or one file per sensor (accelerometer and/or gyroscope), streamed.
void check_sources(const LogArgs& a) {
  if (!a.split.mag.empty())
    throw CLI::ValidationError("--mag",
                               "plumb noise characterises the accelerometer and the "
                               "gyroscope; leave out the magnetometer file");
  a.check_one_source();
}

std::string sci(double v) { return fmt::format("{:.4g}", v); }

void print_summary(const noise::NoiseAnalysis& r) {
  fmt::print("plumb {} noise\n", PLUMB_VERSION);
  fmt::print("log:      {} ({} samples, {:.6g} Hz, {:.1f} s{})\n", r.source, r.samples, r.rate_hz,
             r.duration_s, r.segments > 1 ? fmt::format(", {} pieces", r.segments) : "");
  const double tau_max =
      r.axes.empty() || r.axes[0].curve.points.empty() ? 0.0 : r.axes[0].curve.points.back().tau_s;
  fmt::print(
      "curve:    {} averaging times, {:.3g} .. {:.4g} s; memory for the sums {:.1f} MB\n",
      r.axes.empty() ? 0 : r.axes[0].curve.points.size(),
      r.axes.empty() || r.axes[0].curve.points.empty() ? 0.0 : r.axes[0].curve.points[0].tau_s,
      tau_max, static_cast<double>(r.memory_bytes) / 1e6);
  fmt::print(
      "units: N white noise density [u/sqrt(Hz)], B bias instability [u], K rate random walk "
      "[u/s/sqrt(Hz)];\n       discrete: sigma_d = N*sqrt(rate) [u], sigma_bd = K/sqrt(rate) "
      "[u]\n");
  for (const auto& a : r.axes) {
    const double disp = a.gyro ? kDegPerRad : 1.0 / kStandardGravity;
    const char* du = a.gyro ? "deg/s" : "g";
    const auto& f = a.fit;
    fmt::print("{:<8} adev(1 s) = {} {} ({} {})\n", a.name, sci(a.adev_1s * disp), du,
               sci(a.adev_1s), a.unit);
    fmt::print("         fit:      N = {} +- {}  B = {} +- {}  K = {}{} +- {}   (u = {})\n",
               sci(f.fit.white), sci(f.sigma.white), sci(f.fit.bias_instability),
               sci(f.sigma.bias_instability), f.random_walk_is_bound ? "<= " : "",
               sci(f.random_walk_reported), sci(f.sigma.rate_random_walk), a.unit);
    if (f.fit.quantization > 0 || f.fit.drift > 0)
      fmt::print("                   Q = {} [{}*s]  R = {} [{}/s]\n", sci(f.fit.quantization),
                 a.unit, sci(f.fit.drift), a.unit);
    fmt::print("         read-off: N = {} (tau {:.3g} s)  B = {} (min {} at {:.4g} s)  K = {}{}\n",
               sci(f.read_off.white), f.read_off.white_tau_s, sci(f.read_off.bias_instability),
               sci(f.read_off.min_adev), f.read_off.min_tau_s, sci(f.read_off.rate_random_walk),
               f.read_off.rate_random_walk_tau_s > 0
                   ? fmt::format(" (tau {:.4g} s)", f.read_off.rate_random_walk_tau_s)
                   : " (no +1/2 slope)");
    fmt::print("         discrete: sigma_d = {} {}  sigma_bd = {} {}   chi2/dof {:.3g}\n",
               sci(f.fit.white_discrete(r.rate_hz)), a.unit,
               sci(f.random_walk_reported / std::sqrt(r.rate_hz)), a.unit, f.chi2_per_dof);
  }
}

// The reader's progress (bytes read of the file's size) as a bar on stderr, redrawn when the
// percentage changes.
std::function<void(std::uint64_t, std::uint64_t)> progress_bar() {
  const auto t0 = std::chrono::steady_clock::now();
  auto last_pct = std::make_shared<int>(-1);
  return [t0, last_pct](std::uint64_t done, std::uint64_t total) {
    if (total == 0) return;
    const int pct =
        static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total));
    if (pct == *last_pct) return;
    *last_pct = pct;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int bar = pct / 4;
    std::fprintf(stderr, "\rreading [%-25s] %3d%% %.0f/%.0f MB %.1f s",
                 std::string(bar, '#').c_str(), pct, static_cast<double>(done) / 1e6,
                 static_cast<double>(total) / 1e6, el);
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

void run_noise(const NoiseArgs& a, RunSummary& summary) {
  check_sources(a.log);
  noise::NoiseAnalysisOptions o = a.settings.analysis;
  o.read = a.log.read;
  const std::string& calibration = a.settings.calibration;
  if (!calibration.empty()) o.calibration = io::read_calibration(calibration);
  const bool show_progress = !a.quiet && (a.progress || isatty(STDERR_FILENO));
  if (show_progress) o.progress = progress_bar();
  std::vector<std::string> inputs = a.log.inputs();
  if (!calibration.empty()) inputs.push_back(calibration);
  std::vector<io::OutputPath> outputs;
  for (const auto& [what, path] :
       {std::pair{"the noise file", &a.output}, std::pair{"the Allan deviation CSV", &a.csv},
        std::pair{"the plot", &a.plot}, std::pair{"the PX4 parameter file", &a.px4},
        std::pair{"the ArduPilot parameter file", &a.ardupilot}})
    if (!path->empty()) outputs.push_back({what, *path});
  if (a.report.wanted()) outputs.push_back({"the report", a.report.path()});
  check_files(inputs, outputs);
  auto report_file = a.report.open(inputs);
  report::StreamedTraces traces;
  if (report_file)
    o.on_sample = [&traces](std::size_t i, const double* v, std::size_t n) { traces.add(i, v, n); };
  const noise::NoiseAnalysis r =
      a.log.is_split() ? noise::analyze_still_logs({a.log.split.accel, a.log.split.gyro, ""}, o)
                       : noise::analyze_still_log(a.log.log, o);
  summary.log = r.source;
  summary.samples = r.samples;
  summary.rate_hz = r.rate_hz;
  summary.duration_s = r.duration_s;
  summary.warnings = r.warnings;
  summary.noise = r;
  for (const auto& d : r.decisions) note(a.quiet, d);
  for (const auto& w : r.warnings) note(a.quiet, "warning: " + w);
  for (const auto& ax : r.axes)
    for (const auto& n : ax.fit.notes) note(a.quiet, fmt::format("{}: {}", ax.name, n));
  if (!a.quiet && !a.json) print_summary(r);
  if (!a.output.empty()) {
    formats::KalibrImuNoise k{r.imu_noise(), {}, {}};
    k.rostopic = a.settings.rostopic;
    k.header_comments.push_back(
        fmt::format("written by plumb {} noise from {}", PLUMB_VERSION, r.source));
    k.header_comments.push_back(
        fmt::format("{} samples at {:.6g} Hz ({:.1f} s); weighted fit of the Allan variance "
                    "3Q^2/tau^2 + N^2/tau + (2ln2/pi)B^2 + K^2 tau/3 + R^2 tau^2/2",
                    r.samples, r.rate_hz, r.duration_s));
    formats::write_kalibr_yaml(a.output, k, inputs);
    summary.written.push_back(a.output);
    note(a.quiet, fmt::format("wrote {} (Kalibr imu.yaml)", a.output));
  }
  for (const bool px4 : {true, false}) {
    const std::string& path = px4 ? a.px4 : a.ardupilot;
    if (path.empty()) continue;
    const formats::EkfNoise e =
        px4 ? formats::px4_ekf2_noise(r.imu_noise()) : formats::ardupilot_ekf3_noise(r.imu_noise());
    std::vector<std::string> header = {
        fmt::format("written by plumb {} noise from {} ({} samples at {:.6g} Hz, {:.1f} s)",
                    PLUMB_VERSION, r.source, r.samples, r.rate_hz, r.duration_s)};
    for (auto& line : formats::ekf_noise_notes(e)) header.push_back(std::move(line));
    const auto params = formats::params_of(e);
    io::write_file_atomic(path,
                          px4 ? formats::px4_params_text(params, header)
                              : formats::ardupilot_param_text(params, header),
                          inputs);
    summary.written.push_back(path);
    for (const auto& p : e.params)
      note(a.quiet,
           fmt::format("{}: {} = {:.4g} {} (default {}){}", e.filter, p.name, p.value, p.unit,
                       p.default_value,
                       p.clamped ? fmt::format(", clamped from {:.4g}", p.converted) : ""));
    note(a.quiet, fmt::format("wrote {} ({} IMU noise; bench figures: a lower bound for flight)",
                              path, e.filter));
  }
  if (!a.csv.empty()) {
    io::write_file_atomic(a.csv, report::adev_csv(r), inputs);
    summary.written.push_back(a.csv);
    note(a.quiet, fmt::format("wrote {} (Allan deviation per axis)", a.csv));
  }
  if (!a.plot.empty()) {
    io::write_file_atomic(
        a.plot,
        report::adev_svg(r, fmt::format("Allan deviation: {} ({:.6g} Hz, {:.0f} s)", r.source,
                                        r.rate_hz, r.duration_s)),
        inputs);
    summary.written.push_back(a.plot);
    note(a.quiet, fmt::format("wrote {} (plot)", a.plot));
  }
  if (report_file) {
    report::ReportOptions ro;
    ro.command = command_line();
    a.report.write(std::move(report_file), report::noise_report(r, ro, &traces), a.quiet);
  }
}

struct SimulateStillArgs {
  std::string output;
  std::uint64_t seed = 1;
  double hours = 1, rate_hz = 200;
  double acc_noise = 1.5e-3, acc_walk = 1e-4;    // m/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
  double gyro_noise = 1.5e-4, gyro_walk = 2e-6;  // rad/s/sqrt(Hz), rad/s^2/sqrt(Hz)
  double acc_lsb_per_g = 0, gyro_lsb_per_dps = 0;
  bool quiet = false;
};

void run_simulate_still(const SimulateStillArgs& a) {
  sim::StillOptions o;
  o.seed = a.seed;
  o.rate_hz = a.rate_hz;
  o.duration_s = a.hours * 3600.0;
  o.accel_noise_density.setConstant(a.acc_noise);
  o.accel_bias_walk.setConstant(a.acc_walk);
  o.gyro_noise_density.setConstant(a.gyro_noise);
  o.gyro_bias_walk.setConstant(a.gyro_walk);
  if (a.acc_lsb_per_g > 0) o.accel_counts_per_unit = a.acc_lsb_per_g / kStandardGravity;
  if (a.gyro_lsb_per_dps > 0) o.gyro_counts_per_unit = a.gyro_lsb_per_dps * kDegPerRad;
  const bool tty = !a.quiet && isatty(STDERR_FILENO);
  sim::write_still_csv(o, a.output, [tty](std::uint64_t done, std::uint64_t total) {
    if (!tty || total == 0) return;
    std::fprintf(stderr, "\rwriting %3d%%", static_cast<int>(100.0 * done / total));
    if (done >= total) std::fprintf(stderr, "\n");
  });
  note(a.quiet,
       fmt::format("wrote {} ({:.0f} samples, {:g} h at {:g} Hz; accel N = {:g} m/s^2/sqrt(Hz), "
                   "K = {:g} m/s^3/sqrt(Hz); gyro N = {:g} rad/s/sqrt(Hz), K = {:g} "
                   "rad/s^2/sqrt(Hz))",
                   a.output, std::floor(o.duration_s * o.rate_hz), a.hours, a.rate_hz, a.acc_noise,
                   a.acc_walk, a.gyro_noise, a.gyro_walk));
}

}  // namespace

void add_noise(CLI::App& app) {
  auto a = std::make_shared<NoiseArgs>();
  auto* sub = app.add_subcommand(
      "noise", "Allan deviation and noise terms of a still recording; Kalibr's imu.yaml");
  a->log.add_to(*sub);
  // -o, --csv, --plot, --px4, --ardupilot, --progress, -q, --report and --json are the CLI's
  // own (files it writes, its output).
  sub->add_option("-o,--output", a->output, "Kalibr imu.yaml to write");
  sub->add_option("--csv", a->csv, "Allan deviation per axis to write (CSV)");
  sub->add_option("--plot", a->plot, "Allan deviation plot to write (SVG)");
  sub->add_option("--px4", a->px4,
                  "PX4 .params file to write: EKF2_GYR_NOISE, EKF2_ACC_NOISE, EKF2_GYR_B_NOISE, "
                  "EKF2_ACC_B_NOISE");
  sub->add_option("--ardupilot", a->ardupilot,
                  "ArduPilot .param file to write: EK3_GYRO_P_NSE, EK3_ACC_P_NSE, "
                  "EK3_GBIAS_P_NSE, EK3_ABIAS_P_NSE");
  add_registry_group(*sub, a->settings, options::noise_registry(), "noise");
  sub->add_flag("--progress", a->progress, "Show progress even when stderr is not a terminal");
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing but errors");
  a->report.add_to(*sub);
  sub->add_flag("--json", a->json,
                "Print the summary as JSON on stdout instead of text, also on failure (for "
                "scripts; see the README)");
  sub->callback([a] {
    RunSummary summary;
    summary.command = "noise";
    run_with_summary(a->json, summary, [&] { run_noise(*a, summary); });
  });
}

void add_simulate_still(CLI::App& app) {
  auto a = std::make_shared<SimulateStillArgs>();
  auto* sub = app.add_subcommand(
      "simulate-still", "Simulate a still recording with known white noise and bias random walk");
  sub->add_option("-o,--output", a->output, "Recording to write (CSV, streamed)")->required();
  sub->add_option("--hours", a->hours, "Length [h]")->capture_default_str()->check(positive());
  sub->add_option("--rate", a->rate_hz, "Sampling rate [Hz]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  sub->add_option("--acc-noise", a->acc_noise, "Accel white noise [m/s^2/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--acc-walk", a->acc_walk, "Accel bias random walk [m/s^3/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--gyro-noise", a->gyro_noise, "Gyro white noise [rad/s/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--gyro-walk", a->gyro_walk, "Gyro bias random walk [rad/s^2/sqrt(Hz)]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--acc-lsb-per-g", a->acc_lsb_per_g,
                  "Write the accelerometer as integer counts at this scale [counts/g]");
  sub->add_option("--gyro-lsb-per-dps", a->gyro_lsb_per_dps,
                  "Write the gyroscope as integer counts at this scale [counts/(deg/s)]");
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing");
  sub->callback([a] { run_simulate_still(*a); });
}

}  // namespace plumb::cli
