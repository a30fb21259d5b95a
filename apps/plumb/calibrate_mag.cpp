#include "calibrate_mag.hpp"

#include "common.hpp"

namespace plumb::cli {

void add_mag_flags(CLI::App& app, calib::CalibrationOptions& options) {
  auto& m = options.mag;
  app.add_option("--field-norm", m.field_norm,
                 "Magnetometer: |calibrated field|, e.g. the local field strength in uT")
      ->capture_default_str()
      ->check(positive());
  using Loss = calib::MagCalibrationOptions::Loss;
  add_choice(app, "--mag-robust", m.loss,
             std::vector<std::pair<std::string, Loss>>{
                 {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}, {"none", Loss::kNone}},
             "Magnetometer: robust loss (huber, cauchy, none)");
  app.add_option("--mag-robust-threshold", m.robust_threshold_sigmas,
                 "Magnetometer: spike threshold, x the residuals' robust standard deviation")
      ->capture_default_str()
      ->check(positive());
  app.add_option("--mag-align-tolerance", m.align_gravity_tolerance,
                 "Magnetometer alignment without still poses: use samples with | |a| - g | below "
                 "this fraction of g")
      ->capture_default_str()
      ->check(positive());
  app.add_flag_callback(
      "--mag-no-align", [&options] { options.align_mag = false; },
      "Keep the magnetometer in its own frame (no alignment to the accelerometer)");
  app.add_flag_callback(
      "--no-mag", [&options] { options.calibrate_mag = false; },
      "Do not calibrate the magnetometer");
}

}  // namespace plumb::cli
