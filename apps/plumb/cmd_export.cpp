// plumb export: a calibration file as a C header, Kalibr's imu.yaml, imu_tk's .calib files,
// JSON, or PX4's / ArduPilot's parameter file. Parses flags, calls plumb::formats / plumb::io,
// prints or writes.

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/formats/autopilot_export.hpp"
#include "plumb/formats/c_header.hpp"
#include "plumb/formats/imu_tk.hpp"
#include "plumb/formats/json.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/options/option_registry.hpp"
#include "registry_flags.hpp"
#include "stored_calibration.hpp"

namespace plumb::cli {
namespace {

struct ExportArgs {
  std::string calibration, format, output, noise;
  std::string type = "float";
  std::string prefix = "plumb";
  bool quiet = false;
  StoreChoice store;                  // --store/--device/--session instead of a calibration file
  options::ExportSettings autopilot;  // -f px4 | ardupilot
};

/// A file to write (path) or to print (path empty) with a title for the printed form.
struct Output {
  std::string path, title, text;
};

bool is_autopilot(const std::string& format) { return format == "px4" || format == "ardupilot"; }

// The device id of a sensor: the calibration file's (the log's message named it), else the
// flag's; both, and different, is a contradiction the user must settle.
std::optional<std::uint32_t> device_id(const std::optional<models::LogSource>& from_file,
                                       double flag, const char* flag_name, const std::string& src) {
  const std::uint32_t recorded = from_file ? from_file->device_id : 0;
  const auto given = static_cast<std::uint32_t>(flag);
  if (recorded != 0 && given != 0 && recorded != given)
    throw InputError(fmt::format("{}: the calibration records device id {} ({}); {} {} differs",
                                 src, recorded, from_file->message, flag_name, given));
  if (recorded != 0) return recorded;
  if (given != 0) return given;
  return std::nullopt;
}

// PX4 or ArduPilot parameters; notes say what was composed and what was left out.
Output render_autopilot(const ExportArgs& a, models::ImuCalibration cal, const std::string& src,
                        std::vector<std::string>& notes) {
  const auto& s = a.autopilot;
  formats::AutopilotExportOptions o;
  o.target = a.format == "px4" ? formats::Autopilot::kPx4 : formats::Autopilot::kArduPilot;
  o.instance = s.instance;
  o.accel_device_id = device_id(cal.imu_source, s.device_id, "--device-id", src);
  o.gyro_device_id =
      s.gyro_device_id != 0
          ? std::optional<std::uint32_t>(static_cast<std::uint32_t>(s.gyro_device_id))
          : o.accel_device_id;
  o.mag_device_id = device_id(cal.mag_source, s.mag_device_id, "--mag-device-id", src);
  std::vector<std::string> header = {
      fmt::format("written by plumb {} export -f {} from {}", PLUMB_VERSION, a.format, src),
      o.target == formats::Autopilot::kPx4
          ? "load with QGroundControl: Vehicle Setup > Parameters > Tools > Load from file"
          : "load with Mission Planner (Full Parameter List > Load from file) or MAVProxy "
            "(param load FILE)"};
  const bool imu_corrected = cal.imu_source && cal.imu_source->corrected;
  const bool mag_corrected = cal.mag_source && cal.mag_source->corrected;
  if ((imu_corrected || mag_corrected) && s.log.empty())
    throw InputError(fmt::format(
        "{}: calibrated on readings the autopilot had corrected already ({}): give --log with "
        "the log it came from (a PX4 ULog's CAL_* or an ArduPilot DataFlash log's INS_*/COMPASS_* "
        "parameters), which are composed in so the parameters written are absolute",
        src, imu_corrected ? cal.imu_source->message : cal.mag_source->message));
  if (!s.log.empty()) {
    if (!imu_corrected && !mag_corrected)
      throw CLI::ValidationError(
          "--log",
          "applies to a calibration of autopilot-corrected readings; this one "
          "was fitted to raw readings");
    formats::CorrectedSensors corrected;
    corrected.accel = imu_corrected && cal.accelerometer;
    corrected.gyro = imu_corrected && cal.gyroscope;
    corrected.mag = mag_corrected && cal.magnetometer;
    corrected.accel_id = o.accel_device_id;
    corrected.gyro_id = o.gyro_device_id;
    corrected.mag_id = o.mag_device_id;
    const auto rec = formats::recorded_calibration_of_log(s.log, cal, corrected);
    cal = formats::compose_with_recorded(cal, rec, src);
    for (const auto& n : rec.notes) {
      header.push_back("composed with the log's " + n);
      notes.push_back(fmt::format("composed with {}'s {}", s.log, n));
    }
  }
  const auto e = formats::export_for_autopilot(cal, o, src);
  for (const auto& d : e.dropped)
    notes.push_back(
        fmt::format("left out: {}: {}: {:.4g} {} ({})", d.sensor, d.term, d.cost, d.unit, d.how));
  for (const auto& w : e.warnings) notes.push_back("warning: " + w);
  return {a.output, "", formats::autopilot_file_text(e, header)};
}

std::vector<Output> render(const ExportArgs& a, const models::ImuCalibration& cal,
                           std::vector<std::string>& notes) {
  const std::string src = a.calibration.empty() ? a.store.path : a.calibration;
  if (is_autopilot(a.format)) return {render_autopilot(a, cal, src, notes)};
  if (a.format == "c") {
    const auto type = a.type == "double" ? formats::CType::kDouble : formats::CType::kFloat;
    return {{a.output, "", formats::c_header(cal, type, a.prefix, src)}};
  }
  if (a.format == "json") return {{a.output, "", formats::to_json(cal)}};
  if (a.format == "kalibr") {
    std::optional<formats::KalibrNoiseFile> noise;
    if (!a.noise.empty()) noise = formats::read_kalibr_noise(a.noise);
    return {{a.output, "", formats::kalibr_yaml(cal, noise ? &*noise : nullptr, src)}};
  }
  PLUMB_ENSURE(a.format == "imu_tk", "format checked by the parser");
  if (!cal.accelerometer && !cal.gyroscope)
    throw InputError(fmt::format(
        "{}: imu_tk's .calib files hold an accelerometer or a gyroscope; this calibration has "
        "neither",
        src));
  std::vector<Output> out;
  const std::string base = a.output;
  if (cal.accelerometer)
    out.push_back({base.empty() ? "" : base + "_acc.calib",
                   fmt::format("acc.calib (accelerometer, {} -> {})",
                               to_string(cal.accelerometer->model.input_units),
                               to_string(cal.accelerometer->model.output_units)),
                   formats::to_imu_tk_calib(formats::accel_to_imu_tk(*cal.accelerometer))});
  if (cal.gyroscope)
    out.push_back({base.empty() ? "" : base + "_gyro.calib",
                   fmt::format("gyro.calib (gyroscope, {} -> {}, in the accelerometer frame)",
                               to_string(cal.gyroscope->model.input_units),
                               to_string(cal.gyroscope->model.output_units)),
                   formats::to_imu_tk_calib(formats::gyro_to_imu_tk(*cal.gyroscope))});
  return out;
}

void run(const ExportArgs& a) {
  if (!a.noise.empty() && a.format != "kalibr")
    throw CLI::ValidationError("--noise", "applies to --format kalibr only");
  if (a.format != "c" && (a.type != "float" || a.prefix != "plumb"))
    throw CLI::ValidationError("--type/--prefix", "apply to --format c only");
  const options::ExportSettings none;
  if (!is_autopilot(a.format) && (a.autopilot.instance != none.instance ||
                                  a.autopilot.device_id != 0 || a.autopilot.gyro_device_id != 0 ||
                                  a.autopilot.mag_device_id != 0 || !a.autopilot.log.empty()))
    throw CLI::ValidationError("--instance/--device-id/--log",
                               "apply to --format px4 and ardupilot only");
  if (a.format == "ardupilot" && a.autopilot.instance > 2)
    throw CLI::ValidationError("--instance", "ArduPilot has three IMU slots: 0, 1 or 2");
  if (a.calibration.empty() == a.store.path.empty())
    throw CLI::ValidationError("CALIBRATION", "give a calibration file or --store, one of them");
  const models::ImuCalibration cal =
      a.store.path.empty() ? io::read_calibration(a.calibration) : a.store.latest(a.quiet);
  // Everything is rendered before anything is written: an error leaves no file behind.
  std::vector<std::string> notes;
  const std::vector<Output> outputs = render(a, cal, notes);
  const std::vector<std::string> inputs = {a.calibration, a.noise, a.store.path, a.autopilot.log};
  std::vector<io::OutputPath> files;
  for (const auto& o : outputs)
    if (!o.path.empty()) files.push_back({o.title, o.path});
  check_files(inputs, files);
  for (const auto& o : outputs) {
    if (o.path.empty()) {
      if (outputs.size() > 1) std::fputs(fmt::format("# ---- {}\n", o.title).c_str(), stdout);
      std::fwrite(o.text.data(), 1, o.text.size(), stdout);
    } else {
      io::write_file_atomic(o.path, o.text, inputs);
      note(a.quiet, fmt::format("wrote {}", o.path));
    }
  }
  for (const auto& n : notes) note(a.quiet, n);
  if (a.format == "imu_tk" && cal.magnetometer)
    note(a.quiet, "imu_tk has no magnetometer file: the magnetometer block is not exported");
}

}  // namespace

void add_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* sub = app.add_subcommand(
      "export",
      "Write a calibration as a C header, Kalibr imu.yaml, imu_tk .calib files, JSON, or PX4 / "
      "ArduPilot parameters");
  sub->add_option("CALIBRATION", args->calibration,
                  "calibration file (plumb calibrate -o); with --store, none");
  args->store.add_to(*sub, "the device's latest");
  sub->add_option("--format,-f", args->format, "c | kalibr | imu_tk | json | px4 | ardupilot")
      ->required()
      ->check(CLI::IsMember({"c", "kalibr", "imu_tk", "json", "px4", "ardupilot"}));
  sub->add_option("-o,--output", args->output,
                  "output file (stdout without it); for imu_tk a base name: BASE_acc.calib and "
                  "BASE_gyro.calib");
  sub->add_option("--type", args->type, "C type of the header's arithmetic (c)")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  sub->add_option("--prefix", args->prefix, "C name prefix of functions and macros (c)")
      ->capture_default_str();
  sub->add_option("--noise", args->noise,
                  "Kalibr noise file from `plumb noise` for the noise keys (kalibr)");
  add_registry_group(*sub, args->autopilot, options::export_registry(), "autopilot");
  sub->add_flag("-q,--quiet", args->quiet, "no notes on stderr");
  sub->callback([args] { run(*args); });
}

}  // namespace plumb::cli
