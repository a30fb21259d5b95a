// plumb thermal: the bias-versus-temperature polynomials of a still warm-up log, as YAML and as
// PX4's TC_* and ArduPilot's INS_TCAL* parameters. Parses flags, calls plumb::calib and
// plumb::formats, prints the summary, writes through io::AtomicFile.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/thermal_fit.hpp"
#include "plumb/core/units.hpp"
#include "plumb/formats/autopilot_params.hpp"
#include "plumb/formats/thermal_params.hpp"
#include "plumb/formats/thermal_yaml.hpp"
#include "plumb/io/atomic_file.hpp"
#include "registry_flags.hpp"

namespace plumb::cli {
namespace {

struct ThermalArgs {
  LogArgs log;
  options::ThermalSettings settings;   // the registry's (plumb/options/option_registry.hpp)
  std::string output, px4, ardupilot;  // only the CLI writes files
  bool quiet = false;
};

// Coefficients shown in the units a person reads: deg/s and mg per K^k.
void print_sensor(const calib::ThermalCalibration& c, const calib::ThermalSensor& s) {
  const bool gyro = s.sensor == Sensor::kGyro;
  const double disp = gyro ? kDegPerRad : 1000.0 / kStandardGravity;
  const char* unit = gyro ? "deg/s" : "mg";
  if (!s.fitted) {
    fmt::print("{}: not fitted: {}\n", gyro ? "gyroscope" : "accelerometer", s.refusal);
    return;
  }
  fmt::print("{} [{}/K^k]{}:\n", gyro ? "gyroscope" : "accelerometer", unit,
             s.relative ? ", relative to T_ref (c0 = 0: gravity is constant)" : "");
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const auto& ax = s.axes[static_cast<std::size_t>(a)];
    std::string line = fmt::format("  {}:", axes[a]);
    for (Eigen::Index k = s.relative ? 1 : 0; k < ax.coeffs.size(); ++k)
      line += fmt::format("{} c{} = {:+.4g} ± {:.2g}", k > (s.relative ? 1 : 0) ? ";" : "", k,
                          ax.coeffs[k] * disp, std::sqrt(ax.covariance(k, k)) * disp);
    fmt::print("{}\n", line);
    fmt::print("     residual {:.4g} → {:.4g} {} over {:.1f} K; sigma of the curve ≤ {:.2g} {}\n",
               ax.rmse_before * disp, ax.rmse_after * disp, unit, c.t_max_c - c.t_min_c,
               std::max({ax.sigma_at(c.t_min_c, c.t_ref_c), ax.sigma_at(c.t_max_c, c.t_ref_c),
                         ax.sigma_at(c.t_ref_c, c.t_ref_c)}) *
                   disp,
               unit);
  }
}

void print_summary(const calib::ThermalCalibration& c) {
  fmt::print("plumb {} thermal\n", PLUMB_VERSION);
  fmt::print("log:      {} ({} windows of {:.3g} s, {} still)\n", c.source, c.windows, c.window_s,
             c.still_windows);
  fmt::print("sweep:    {:.2f} .. {:.2f} degC ({:.1f} K), T_ref {:.2f} degC, order {}\n", c.t_min_c,
             c.t_max_c, c.t_max_c - c.t_min_c, c.t_ref_c, c.order);
  print_sensor(c, c.gyro);
  print_sensor(c, c.accel);
  for (const auto& d : c.diagnostics)
    fmt::print("{}: {}\n", d.severity == Severity::kWarning ? "warning" : "note", d.message);
}

void run(const ThermalArgs& a) {
  a.log.check_one_source();
  std::vector<io::OutputPath> outs{{"the thermal calibration", a.output}};
  if (!a.px4.empty()) outs.push_back({"the PX4 parameters", a.px4});
  if (!a.ardupilot.empty()) outs.push_back({"the ArduPilot parameters", a.ardupilot});
  check_files(a.log.inputs(), outs);
  const io::ImuLog log = a.log.read_log();
  const calib::ThermalCalibration cal = calib::fit_thermal(log, a.settings.fit);
  // The files are made before any is written: a refused export leaves none half-done.
  formats::ThermalExportOptions ids =
      a.log.is_split() ? formats::ThermalExportOptions{} : formats::thermal_ids_of(a.log.log, log);
  ids.instance = a.settings.ids.instance;
  if (a.settings.ids.accel_device_id) ids.accel_device_id = a.settings.ids.accel_device_id;
  if (a.settings.ids.gyro_device_id) ids.gyro_device_id = a.settings.ids.gyro_device_id;
  const std::vector<std::string> header{
      fmt::format("plumb {} thermal calibration of {}", PLUMB_VERSION, cal.source),
      fmt::format("sweep {:.2f} .. {:.2f} degC, order {}", cal.t_min_c, cal.t_max_c, cal.order)};
  std::string px4_text, ardupilot_text;
  if (!a.px4.empty())
    px4_text = formats::px4_params_text(formats::px4_thermal_params(cal, ids), header);
  if (!a.ardupilot.empty())
    ardupilot_text =
        formats::ardupilot_param_text(formats::ardupilot_thermal_params(cal, ids), header);
  const auto inputs = a.log.inputs();
  io::write_file_atomic(a.output, formats::thermal_yaml(cal), inputs);
  if (!a.px4.empty()) io::write_file_atomic(a.px4, px4_text, inputs);
  if (!a.ardupilot.empty()) io::write_file_atomic(a.ardupilot, ardupilot_text, inputs);
  if (!a.quiet) print_summary(cal);
}

}  // namespace

void add_thermal(CLI::App& app) {
  auto a = std::make_shared<ThermalArgs>();
  auto* sub = app.add_subcommand(
      "thermal", "Fit the bias-versus-temperature polynomials of a still warm-up log");
  a->log.add_to(*sub);
  add_registry_group(*sub, a->settings, options::thermal_registry(), "thermal");
  sub->add_option("-o,--output", a->output, "Thermal calibration to write (YAML)")->required();
  sub->add_option("--px4", a->px4, "Also write PX4's TC_A*/TC_G* parameters (.params)");
  sub->add_option("--ardupilot", a->ardupilot,
                  "Also write ArduPilot's INS_TCAL* parameters (.param)");
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
