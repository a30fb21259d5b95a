// plumb compare: two calibrations, their parameters and their residuals on one log.

#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/eval/compare.hpp"
#include "plumb/formats/load_calibration.hpp"
#include "plumb/io/calibration_file.hpp"

namespace plumb::cli {
namespace {

struct CompareArgs {
  std::string a, b;
  LogArgs log;
  std::string imu_tk_accel_out = "m/s^2", imu_tk_gyro_out = "rad/s";
};

}  // namespace

models::ImuCalibration load_calibration_spec(const std::string& spec,
                                             const models::ImuCalibration* other,
                                             const std::string& imu_tk_accel_out,
                                             const std::string& imu_tk_gyro_out) {
  formats::LoadOptions o;
  if (other && other->accelerometer) o.imu_tk_accel_input = other->accelerometer->model.input_units;
  if (other && other->gyroscope) o.imu_tk_gyro_input = other->gyroscope->model.input_units;
  const auto aout = parse_accel_units(imu_tk_accel_out);
  const auto gout = parse_gyro_units(imu_tk_gyro_out);
  if (!aout || !gout || *aout == AccelUnits::kCounts || *gout == GyroUnits::kCounts)
    throw CLI::ValidationError("--imu-tk-*-units", "expected m/s^2 or g, rad/s or deg/s");
  o.imu_tk_accel_output = *aout;
  o.imu_tk_gyro_output = *gout;
  return formats::load_calibration(spec, o);
}

namespace {

std::string v3(const Eigen::Vector3d& v) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", v[0], v[1], v[2]);
}

}  // namespace

void print_comparison(const models::ImuCalibration& a, const models::ImuCalibration& b,
                      const io::ImuLog& log, const std::string& name_a, const std::string& name_b) {
  const auto c = eval::compare_calibrations(a, b, log);
  fmt::print("compare on {} ({} still poses, {} motions)\n", log.source, c.poses, c.motions);
  fmt::print("  A: {}\n  B: {}\n", name_a, name_b);
  const auto& ma = a.accelerometer->model;
  const auto& mb = b.accelerometer->model;
  const double f = accel_factor(mb.output_units, ma.output_units);
  fmt::print("accelerometer (B in A's output units; plumb's frame, T lower-triangular)\n");
  fmt::print("  bias               A {}  B {}  B-A {}\n", v3(ma.bias), v3(mb.bias),
             v3(mb.bias - ma.bias));
  fmt::print("  scale              A {}  B {}  B/A-1 {}\n", v3(ma.scale), v3(mb.scale * f),
             v3((mb.scale * f).cwiseQuotient(ma.scale) - Eigen::Vector3d::Ones()));
  fmt::print("  nonorthogonality   A {}  B {}  B-A {}\n", v3(ma.nonorthogonality),
             v3(mb.nonorthogonality), v3(mb.nonorthogonality - ma.nonorthogonality));
  fmt::print("  RMSE of |a| - g over {} pose means: A {:.6f}  B {:.6f} {}\n", c.poses,
             c.a.accel_rmse, c.b.accel_rmse, to_string(ma.output_units));
  if (a.gyroscope && b.gyroscope) {
    const auto& ga = a.gyroscope->model;
    const auto& gb = b.gyroscope->model;
    const double fg = gyro_factor(gb.output_units, ga.output_units);
    fmt::print("gyroscope (B in A's output units)\n");
    fmt::print("  bias               A {}  B {}  B-A {}\n", v3(ga.bias), v3(gb.bias),
               v3(gb.bias - ga.bias));
    fmt::print("  matrix             max |B-A| {:.3g} (max |A| {:.3g})\n",
               (gb.matrix * fg - ga.matrix).cwiseAbs().maxCoeff(), ga.matrix.cwiseAbs().maxCoeff());
    const auto da = ga.decompose(), db = gb.decompose();
    fmt::print("  scale              A {}  B {}\n", v3(da.scale), v3(db.scale * fg));
    if (c.a.gyro_rms_deg && c.b.gyro_rms_deg)
      fmt::print("  gravity-prediction RMS over {} motions: A {:.4f} deg  B {:.4f} deg\n",
                 c.motions, *c.a.gyro_rms_deg, *c.b.gyro_rms_deg);
  }
}

namespace {

void run(const CompareArgs& args) {
  std::vector<std::string> inputs = args.log.inputs();
  for (const auto* spec : {&args.a, &args.b})
    for (auto& p : calibration_spec_paths(*spec)) inputs.push_back(std::move(p));
  check_files(inputs, {});
  const models::ImuCalibration a =
      load_calibration_spec(args.a, nullptr, args.imu_tk_accel_out, args.imu_tk_gyro_out);
  const models::ImuCalibration b =
      load_calibration_spec(args.b, &a, args.imu_tk_accel_out, args.imu_tk_gyro_out);
  print_comparison(a, b, args.log.read_log(), args.a, args.b);
}

}  // namespace

void add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto* sub = app.add_subcommand(
      "compare", "Compare two calibrations (plumb YAML or imu_tk ACC.calib[,GYRO.calib]) on a log");
  sub->add_option("A", a->a, "First calibration")->required();
  sub->add_option("B", a->b, "Second calibration")->required();
  a->log.add_to(*sub);
  sub->add_option("--imu-tk-accel-units", a->imu_tk_accel_out,
                  "Output units of an imu_tk accelerometer .calib")
      ->capture_default_str();
  sub->add_option("--imu-tk-gyro-units", a->imu_tk_gyro_out,
                  "Output units of an imu_tk gyroscope .calib")
      ->capture_default_str();
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
