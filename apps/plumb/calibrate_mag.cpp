#include "calibrate_mag.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <cmath>

namespace plumb::cli {
namespace {

std::string vec3(const Eigen::Vector3d& v, int prec) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v[0], prec, v[1], prec, v[2], prec);
}

// Decimals that show about five significant digits of the largest entry.
int decimals(double magnitude) {
  if (!(magnitude > 0)) return 4;
  return std::max(0, 4 - static_cast<int>(std::floor(std::log10(magnitude))));
}

// The matrix, and beside it its entries' 1-sigma (two significant digits) when there are any.
void print_mat(const char* name, const Eigen::Matrix3d& m, const Eigen::Matrix3d& sigma) {
  const int p = decimals(m.cwiseAbs().maxCoeff());
  for (int r = 0; r < 3; ++r) {
    std::string line = fmt::format(
        "{:<6}{} {:>{w}.{p}f} {:>{w}.{p}f} {:>{w}.{p}f} {}", r == 0 ? name : "", r == 0 ? "[" : " ",
        m(r, 0), m(r, 1), m(r, 2), r == 2 ? "]" : " ", fmt::arg("w", p + 6), fmt::arg("p", p));
    if (sigma.any())
      line += fmt::format("  {} {:>8.2g} {:>8.2g} {:>8.2g} {}", r == 0 ? "1-sigma [" : "         ",
                          sigma(r, 0), sigma(r, 1), sigma(r, 2), r == 2 ? "]" : "");
    fmt::print("{}\n", line);
  }
}

}  // namespace

void MagArgs::add_to(CLI::App& app) {
  app.add_option("--field-norm", field_norm,
                 "Magnetometer: |calibrated field|, e.g. the local field strength in uT")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--mag-robust", robust, "Magnetometer: robust loss (huber, cauchy, none)")
      ->capture_default_str()
      ->check(CLI::IsMember({"huber", "cauchy", "none"}));
  app.add_option("--mag-robust-threshold", robust_sigmas,
                 "Magnetometer: spike threshold, x the residuals' robust standard deviation")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--mag-align-tolerance", align_tolerance,
                 "Magnetometer alignment without still poses: use samples with | |a| - g | below "
                 "this fraction of g")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--mag-no-align", no_align,
               "Keep the magnetometer in its own frame (no alignment to the accelerometer)");
  app.add_flag("--no-mag", skip, "Do not calibrate the magnetometer");
}

std::optional<calib::MagCalibration> fit_mag_from_args(
    const io::ImuLog& log, const MagArgs& args, const calib::AccelCalibration* accel_or_null) {
  if (!log.has_mag() || args.skip) return std::nullopt;
  calib::MagCalibrationOptions o;
  o.field_norm = args.field_norm;
  o.robust_threshold_sigmas = args.robust_sigmas;
  o.align_gravity_tolerance = args.align_tolerance;
  o.loss = args.robust == "cauchy" ? calib::MagCalibrationOptions::Loss::kCauchy
           : args.robust == "none" ? calib::MagCalibrationOptions::Loss::kNone
                                   : calib::MagCalibrationOptions::Loss::kHuber;
  std::string why;
  if (!o.IsValid(&why)) throw CLI::ValidationError("magnetometer", why);
  if (!accel_or_null || args.no_align || !log.has_accel()) return calib::calibrate_mag(log, o);
  calib::MagAlignmentReference ref;
  ref.accel = accel_or_null->fit.model;
  ref.gravity = accel_or_null->fit.gravity;
  for (const auto& p : accel_or_null->poses)
    ref.still.insert(ref.still.end(), p.parts.begin(), p.parts.end());
  return calib::calibrate_mag(log, o, &ref);
}

void print_mag(const calib::MagCalibration& cal) {
  const auto& m = cal.model;
  const std::string in_u(to_string(m.input_units));
  fmt::print("magnetometer{}\n", m.aligned_to_accelerometer ? " (in the accelerometer frame)" : "");
  fmt::print("units:       {} -> |m| = {:.10g}\n", in_u, m.field_norm);
  fmt::print("samples:     {} ({} spikes beyond {:.3g} % of the field)\n", cal.samples,
             cal.rejected, cal.robust_threshold_percent);
  fmt::print("RMS of |m| - r: {:.3f} % ({}) -> {:.3f} % ({:.3f} % without the spikes)\n",
             cal.rmse_before_percent, cal.before_model, cal.rmse_after_percent,
             cal.rmse_after_inliers_percent);
  fmt::print("coverage:    {:.0f} % of {} directions{}\n", 100 * cal.coverage,
             cal.coverage_directions,
             cal.missing_directions.empty() ? std::string()
                                            : fmt::format(" (no samples with {} along the field)",
                                                          fmt::join(cal.missing_directions, ", ")));
  fmt::print("cond(A):     {:.4g} (longest / shortest radius of the raw ellipsoid)\n",
             cal.condition);
  const int hp = decimals(std::max(1.0, m.offset.cwiseAbs().maxCoeff()));
  fmt::print("h = {} {}  (1-sigma {})\n", vec3(m.offset, std::min(hp, 6)), in_u,
             vec3(cal.offset_sigma, std::min(hp + 1, 7)));
  print_mat(m.aligned_to_accelerometer ? "R*A" : "A", m.matrix, cal.model_matrix_sigma);
  if (cal.alignment) {
    const auto& a = *cal.alignment;
    fmt::print(
        "alignment:   {} samples ({}): dip {:.2f} deg (1-sigma {:.2g}), spread {:.2f} deg ({:.2f} "
        "deg unaligned)\n",
        a.samples, a.selection, a.dip_deg, a.dip_sigma_deg, a.dip_spread_deg,
        a.dip_spread_before_deg);
    const Eigen::AngleAxisd aa(a.R_a_m);
    fmt::print(
        "R_a_m:       {:.2f} deg about {}  (1-sigma about x, y, z: {} deg)\n",
        aa.angle() * kDegPerRad, vec3(aa.axis(), 3),
        fmt::format("({:.2g}, {:.2g}, {:.2g})", a.rotation_sigma_rad[0] * kDegPerRad,
                    a.rotation_sigma_rad[1] * kDegPerRad, a.rotation_sigma_rad[2] * kDegPerRad));
  }
  fmt::print("compensation (mag_n raw in {}, MAG_f calibrated):\n", in_u);
  for (int r = 0; r < 3; ++r) {
    const double c = -(m.matrix.row(r) * m.offset)(0);
    fmt::print("  MAG_f{} = {:.6g}*mag_nx {:+.6g}*mag_ny {:+.6g}*mag_nz {:+.6g}\n", "xyz"[r],
               m.matrix(r, 0), m.matrix(r, 1), m.matrix(r, 2), c);
  }
}

io::MagBlock mag_block(const calib::MagCalibration& cal) {
  io::MagBlock b;
  b.model = cal.model;
  if (cal.alignment) b.dip_deg = cal.alignment->dip_deg;
  b.fit = io::MagFitInfo{cal.samples, cal.rejected, cal.rmse_before_percent, cal.rmse_after_percent,
                         cal.coverage};
  if (cal.offset_sigma.any()) {
    io::MagSigma sg;
    sg.offset = cal.offset_sigma;
    sg.matrix = cal.model_matrix_sigma;
    if (cal.alignment) {
      sg.rotation_deg = cal.alignment->rotation_sigma_rad * kDegPerRad;
      sg.dip_deg = cal.alignment->dip_sigma_deg;
    }
    b.sigma = sg;
  }
  return b;
}

}  // namespace plumb::cli
