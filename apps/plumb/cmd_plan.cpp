// plumb plan: the expected 1-sigma of each accelerometer (and, with --gyro-noise, gyroscope)
// parameter for a protocol, before recording it, so users know how many poses and how long a
// hold they need.

#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"
#include "plumb/io/text_file.hpp"
#include "plumb/plan/plan.hpp"

namespace plumb::cli {
namespace {

// The flags bind to the plan options; the noise densities are given in the units flags name
// and converted when the plan is made.
struct PlanArgs {
  plan::AccelPlanOptions accel;
  plan::GyroPlanOptions gyro;
  double acc_noise = 150e-6;  // a typical MEMS part, g/sqrt(Hz); the library has no default
  std::string units = "g";
  std::string directions;
  double gyro_noise = 0;  // 0: no gyroscope part
  std::string gyro_units = "rad/s";
};

void print_gyro(const PlanArgs& a, const plan::AccelPlanOptions& protocol) {
  plan::GyroPlanOptions o = a.gyro;
  o.protocol = protocol;
  const double to_rad = a.gyro_units == "deg/s" ? 1.0 / kDegPerRad : 1.0;
  o.gyro_noise_density = a.gyro_noise * to_rad;
  std::string why;
  if (!o.IsValid(&why)) throw CLI::ValidationError("plan", why);
  const plan::GyroPlan plan = plan::plan_gyro(o);
  const std::string& u = a.gyro_units;
  fmt::print("\ngyroscope\n");
  fmt::print("motions:  {} ({}), move {:g} s ({:.3g} s integrated); bias: {}\n", plan.motions,
             a.directions.empty() ? "shortest rotations between the cube's orientations"
                                  : "shortest rotations between the directions",
             a.gyro.move_s, plan.integrated_s,
             o.fit_bias ? "fitted with the motions (--gyro-bias fit)" : "the still start's mean");
  fmt::print(
      "noise:    {:.4g} {}/sqrt(Hz) -> {:.4g} mrad of angle random walk per motion; {:.4g} mrad "
      "per pose-end gravity direction\n",
      a.gyro_noise, u, 1e3 * plan.sigma_angle_rad, 1e3 * plan.sigma_direction_rad);
  fmt::print("turned:   {:.0f} deg about x, {:.0f} deg about y, {:.0f} deg about z\n\n",
             plan.turned_rad[0] * kDegPerRad, plan.turned_rad[1] * kDegPerRad,
             plan.turned_rad[2] * kDegPerRad);
  fmt::print("{:<8}{:>14}  {}\n", "param", "1-sigma", "units");
  const auto& names = plan::gyro_param_names();
  for (int k = 0; k < 12; ++k) {
    const auto& name = names[static_cast<std::size_t>(k)];
    if (k < 3)
      fmt::print("{:<8}{:>14.4g}  {}\n", name, plan.sigma[k] / to_rad, u);
    else if (k == 3 || k == 7 || k == 11)  // the diagonal: scales
      fmt::print("{:<8}{:>14.4g}  ppm\n", name, plan.sigma[k] * 1e6);
    else  // off the diagonal: misalignment and non-orthogonality, small angles
      fmt::print("{:<8}{:>14.4g}  mrad\n", name, plan.sigma[k] * 1e3);
  }
  fmt::print("\n");
  for (const auto& line : plan.advice) fmt::print("advice: {}\n", line);
}

void run(const PlanArgs& a) {
  plan::AccelPlanOptions o = a.accel;
  o.accel_noise_density = a.acc_noise;
  o.gravity = a.units == "g" ? 1.0 : kStandardGravity;
  if (!a.directions.empty()) {
    o.directions = plan::parse_plan_directions(
        io::read_text_file(a.directions, io::kMaxSmallFileBytes, "a list of directions"),
        a.directions);
  }
  std::string why;
  if (!o.IsValid(&why)) throw CLI::ValidationError("plan", why);
  const plan::AccelPlan plan = plan::plan_accel(o);

  const std::string& u = a.units;
  fmt::print("plumb {} plan: accelerometer\n", PLUMB_VERSION);
  fmt::print(
      "protocol: {} poses ({} distinct orientations, {}), hold {:g} s ({:.3g} s kept){}, "
      "{:g} Hz\n",
      o.poses, plan.distinct_orientations,
      a.directions.empty() ? "cube faces, corners, edges" : a.directions, o.hold_s, plan.kept_s,
      o.still_start_s > 0 ? fmt::format(", still start {:g} s", o.still_start_s) : "", o.rate_hz);
  fmt::print("noise:    {:.4g} {}/sqrt(Hz) -> {:.4g} {} per pose mean; {:.0f} s of still data\n",
             a.acc_noise, u, plan.sigma_pose, u, plan.recording_s);
  fmt::print(
      "condition number {:.3g}; worst noise amplification {:.3g}x (calibrate warns above {:g}x, "
      "refuses above {:g}x)\n\n",
      plan.condition_number, plan.worst_amplification, o.warn_amplification, o.max_amplification);
  fmt::print("{:<8}{:>14}  {}\n", "param", "1-sigma", "units");
  const auto& names = plan::accel_param_names();
  for (int k = 0; k < 9; ++k) {
    if (k < 3)
      fmt::print("{:<8}{:>14.4g}  {}\n", names[k], plan.sigma[k], u);
    else if (k < 6)
      fmt::print("{:<8}{:>14.4g}  ppm\n", names[k], plan.sigma[k] * 1e6);
    else
      fmt::print("{:<8}{:>14.4g}  mrad\n", names[k], plan.sigma[k] * 1e3);
  }
  for (Eigen::Index k = 0; k < plan.extra_sigma.size(); ++k) {
    const char* name = models::extra_param_name(o.model, static_cast<int>(k));
    if (o.model == models::AccelModelKind::kQuadratic)  // as a fraction of the reading at 1 g
      fmt::print("{:<8}{:>14.4g}  ppm of the reading at 1 g ({:.3g} per {})\n", name,
                 plan.extra_sigma[k] * o.gravity * 1e6, plan.extra_sigma[k], u);
    else
      fmt::print("{:<8}{:>14.4g}  ppm\n", name, plan.extra_sigma[k] * 1e6);
  }
  if (plan.extra_sigma.size() > 0)
    fmt::print("(the {} model: the nine above are fitted with its terms)\n",
               models::to_string(o.model));
  fmt::print("\n");
  for (const auto& line : plan.advice) fmt::print("advice: {}\n", line);
  if (a.gyro_noise > 0) print_gyro(a, o);
}

}  // namespace

void add_plan(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  auto* sub = app.add_subcommand(
      "plan",
      "Expected 1-sigma of each accelerometer (and with --gyro-noise, gyroscope) parameter for a "
      "protocol, before recording it (from the fits' own information at the nominal model)");
  sub->add_option("--poses", a->accel.poses, "Still poses, the still start included")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--hold", a->accel.hold_s,
                  "Time each pose is held still [s]; the static detector keeps 1.2 s less (its 1 s "
                  "window and 0.1 s trims)")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--still-start", a->accel.still_start_s,
                  "Still start, the first pose [s]; 0: as long as the others (the fit counts "
                  "at most twice the median pose)")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--rate", a->accel.rate_hz, "Sample rate [Hz]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--accel-noise", a->acc_noise,
                  "Accelerometer white noise density [units/sqrt(Hz)] (plumb noise measures it; "
                  "per-sample sigma = density * sqrt(rate))")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--units", a->units, "Units of the noise density and the bias sigmas")
      ->capture_default_str()
      ->check(CLI::IsMember({"g", "m/s^2"}));
  sub->add_option("--directions", a->directions,
                  "File of gravity directions in the sensor frame, 'x y z' a line, cycled to "
                  "--poses; default: the 6 faces, 8 corners and 12 edges of a cube")
      ->check(CLI::ExistingFile);
  add_choice(
      *sub, "--acc-model", a->accel.model,
      std::vector<std::pair<std::string, models::AccelModelKind>>{
          {"linear", models::AccelModelKind::kLinear},
          {"seed9", models::AccelModelKind::kLinear},
          {"quadratic", models::AccelModelKind::kQuadratic},
          {"asymmetric", models::AccelModelKind::kAsymmetric},
          {"temperature", models::AccelModelKind::kTemperature}},
      "Plan for an extended accelerometer model too: linear (the 9 parameters), quadratic or "
      "asymmetric "
      "(its extra terms' 1-sigma)");
  sub->add_option("--gyro-noise", a->gyro_noise,
                  "Gyroscope white noise density [--gyro-units/sqrt(Hz)] (the angle random walk; "
                  "plumb noise measures it): adds the gyroscope's expected 1-sigma")
      ->check(positive());
  sub->add_option("--gyro-units", a->gyro_units,
                  "Units of the gyro noise density and the gyro bias sigmas")
      ->capture_default_str()
      ->check(CLI::IsMember({"rad/s", "deg/s"}));
  sub->add_option("--move", a->gyro.move_s,
                  "Time each rotation between poses takes [s]; the gyro is integrated 1.2 s "
                  "longer (the detector's losses at both pose ends)")
      ->capture_default_str()
      ->check(positive());
  add_choice(*sub, "--gyro-bias", a->gyro.fit_bias,
             std::vector<std::pair<std::string, bool>>{{"still", false}, {"fit", true}},
             "Gyro bias as calibrate will take it: 'still' (mean of the still start) or "
             "'fit' (refined with the motions)");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
