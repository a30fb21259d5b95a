// plumb export: a calibration file as a C header, Kalibr's imu.yaml, imu_tk's .calib files or
// JSON. Parses flags, calls plumb::formats / plumb::io, prints or writes.

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/formats/c_header.hpp"
#include "plumb/formats/imu_tk.hpp"
#include "plumb/formats/json.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/io/calibration_file.hpp"
#include "stored_calibration.hpp"

namespace plumb::cli {
namespace {

struct ExportArgs {
  std::string calibration, format, output, noise;
  std::string type = "float";
  std::string prefix = "plumb";
  bool quiet = false;
  StoreChoice store;  // --store/--device/--session instead of a calibration file
};

/// A file to write (path) or to print (path empty) with a title for the printed form.
struct Output {
  std::string path, title, text;
};

std::vector<Output> render(const ExportArgs& a, const models::ImuCalibration& cal) {
  const std::string src = a.calibration.empty() ? a.store.path : a.calibration;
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
  if (a.calibration.empty() == a.store.path.empty())
    throw CLI::ValidationError("CALIBRATION", "give a calibration file or --store, one of them");
  const models::ImuCalibration cal =
      a.store.path.empty() ? io::read_calibration(a.calibration) : a.store.latest(a.quiet);
  // Everything is rendered before anything is written: an error leaves no file behind.
  const std::vector<Output> outputs = render(a, cal);
  const std::vector<std::string> inputs = {a.calibration, a.noise, a.store.path};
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
  if (a.format == "imu_tk" && cal.magnetometer)
    note(a.quiet, "imu_tk has no magnetometer file: the magnetometer block is not exported");
}

}  // namespace

void add_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* sub = app.add_subcommand(
      "export", "Write a calibration as a C header, Kalibr imu.yaml, imu_tk .calib files or JSON");
  sub->add_option("CALIBRATION", args->calibration,
                  "calibration file (plumb calibrate -o); with --store, none");
  args->store.add_to(*sub, "the device's latest");
  sub->add_option("--format,-f", args->format, "c | kalibr | imu_tk | json")
      ->required()
      ->check(CLI::IsMember({"c", "kalibr", "imu_tk", "json"}));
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
  sub->add_flag("-q,--quiet", args->quiet, "no notes on stderr");
  sub->callback([args] { run(*args); });
}

}  // namespace plumb::cli
