// The magnetometer calibration of a log: the ellipsoid fit, then, with a calibrated
// accelerometer, the alignment to its frame and the aligned matrix's uncertainty.

#include "plumb/calib/mag_calibrator.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "calib/ceres_support.hpp"
#include "calib/mag_detail.hpp"
#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

using detail::add;
using detail::set_alignment_sigmas;
using Options = MagCalibrationOptions;

}  // namespace

bool MagCalibrationOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(field_norm > 0) || !std::isfinite(field_norm)) return bad("field_norm must be positive");
  if (min_samples < 10) return bad("min_samples must be at least 10");
  if (!(robust_threshold_sigmas > 0)) return bad("robust_threshold_sigmas must be positive");
  if (!(min_robust_threshold > 0)) return bad("min_robust_threshold must be positive");
  if (!(min_thickness >= 0 && min_thickness < 1)) return bad("min_thickness must be in [0, 1)");
  if (!(max_amplification > warn_amplification)) return bad("max_amplification must exceed warn");
  if (!(warn_coverage >= 0 && warn_coverage <= 1)) return bad("warn_coverage must be in [0, 1]");
  if (coverage_subdivisions < 0 || coverage_subdivisions > 4)
    return bad("coverage_subdivisions must be 0 to 4");
  if (max_iterations < 1) return bad("max_iterations must be positive");
  if (!(align_gravity_tolerance > 0)) return bad("align_gravity_tolerance must be positive");
  if (!(max_accel_gap_s > 0)) return bad("max_accel_gap_s must be positive");
  if (min_align_samples < 4) return bad("min_align_samples must be at least 4");
  if (!(align_robust_sigmas > 0)) return bad("align_robust_sigmas must be positive");
  return true;
}

std::string describe(const MagAlignment& a) {
  return a.selection == MagPairSelection::kStillIntervals
             ? std::string("still intervals")
             : fmt::format("|a| within {:g} % of g", 100 * a.gravity_tolerance);
}

MagCalibration calibrate_mag(const io::ImuLog& log, const Options& options,
                             const MagAlignmentReference* reference) {
  if (!log.has_mag()) throw InputError(fmt::format("{}: no magnetometer columns", log.source));
  Options o = options;
  const bool units_assumed = !o.input_units && !log.mag_units;
  if (!o.input_units) o.input_units = log.mag_units ? *log.mag_units : MagUnits::kCounts;
  MagCalibration s;
  try {
    s = fit_mag(log.mag_raw, o);
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
  if (units_assumed)
    add(s, DiagnosticCode::kUnitsNotStated, Severity::kNote,
        "magnetometer units: counts (not stated in the log)");
  if (!reference || !log.has_accel()) return s;

  // Pairs: the calibrated accelerometer interpolated to each magnetometer timestamp.
  std::vector<char> still;
  if (!reference->still.empty()) {
    still.assign(log.size(), 0);
    for (const auto& r : reference->still)
      for (std::size_t i = r.begin; i < std::min(r.end, log.size()); ++i) still[i] = 1;
  }
  std::vector<Eigen::Vector3d> down, field;
  std::vector<std::size_t> paired;  // the magnetometer sample of each pair
  const double g = reference->gravity;
  for (std::size_t j = 0; j < log.mag_raw.size(); ++j) {
    const double t = log.mag_t_s[j];
    auto it = std::lower_bound(log.t_s.begin(), log.t_s.end(), t);
    if (it == log.t_s.end()) continue;
    std::size_t i1 = static_cast<std::size_t>(it - log.t_s.begin());
    std::size_t i0 = i1;
    if (log.t_s[i1] > t) {
      if (i1 == 0) continue;
      i0 = i1 - 1;
    }
    if (log.t_s[i1] - log.t_s[i0] > o.max_accel_gap_s) continue;
    if (!still.empty() && !(still[i0] && still[i1])) continue;
    const double w = i1 == i0 ? 0.0 : (t - log.t_s[i0]) / (log.t_s[i1] - log.t_s[i0]);
    const Eigen::Vector3d a_raw = (1 - w) * log.accel_raw[i0] + w * log.accel_raw[i1];
    const double temp_c =
        log.has_temp() ? (1 - w) * log.temp_c[i0] + w * log.temp_c[i1] : kNoTemperature;
    const Eigen::Vector3d f = reference->accel.apply(a_raw, temp_c);
    if (still.empty() && std::abs(f.norm() - g) > o.align_gravity_tolerance * g) continue;
    down.push_back(-f.normalized());
    field.push_back(s.unaligned.apply(log.mag_raw[j]).normalized());
    paired.push_back(j);
  }
  MagAlignment al;
  try {
    al = align_mag_to_accel(down, field, o);
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
  if (s.covariance.any()) {
    // The soft iron's error moves the field directions the rotation was fitted to:
    // δ(θ, s) = K·δp, K = −(J_θᵀJ_θ)⁻¹·J_θᵀ·J_p (see the header).
    const auto np = static_cast<Eigen::Index>(paired.size());
    Eigen::MatrixXd Jt(np, 4), Jp(np, 9);
    for (Eigen::Index i = 0; i < np; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const auto jr = dip_residual_jacobian(down[k], al.R_a_m, s.unaligned, log.mag_raw[paired[k]]);
      Jt.row(i) = jr.rotation_dip;
      Jp.row(i) = jr.mag;
    }
    const Eigen::Matrix4d info = Jt.transpose() * Jt;
    const Eigen::Matrix<double, 4, 9> K = -info.ldlt().solve(Jt.transpose() * Jp);
    al.covariance += K * s.covariance * K.transpose();
    set_alignment_sigmas(al);
    // Joint covariance of (h, a, δθ) and the aligned matrix' 1-sigma from it.
    Eigen::Matrix<double, 12, 12> C;
    C.topLeftCorner<9, 9>() = s.covariance;
    C.bottomLeftCorner<3, 9>() = K.topRows<3>() * s.covariance;
    C.topRightCorner<9, 3>() = C.bottomLeftCorner<3, 9>().transpose();
    C.bottomRightCorner<3, 3>() = al.covariance.topLeftCorner<3, 3>();
    Eigen::Matrix<double, 9, 12> G = Eigen::Matrix<double, 9, 12>::Zero();
    G.rightCols<9>() = aligned_matrix_jacobian(al.R_a_m, s.unaligned.matrix);
    const Eigen::Matrix<double, 9, 1> var = (G * C * G.transpose()).diagonal();
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c)
        s.model_matrix_sigma(i, c) = std::sqrt(std::max(0.0, var[3 * i + c]));
  }
  al.selection = still.empty() ? MagPairSelection::kNearGravity : MagPairSelection::kStillIntervals;
  al.gravity_tolerance = still.empty() ? o.align_gravity_tolerance : 0.0;
  add(s, DiagnosticCode::kAlignment, Severity::kNote,
      fmt::format("alignment: {} magnetometer samples paired with the accelerometer ({})",
                  al.samples, describe(al)),
      {{"samples", static_cast<double>(al.samples)}});
  s.model.matrix = al.R_a_m * s.unaligned.matrix;
  s.model.aligned_to_accelerometer = true;
  if (al.dip_spread_deg > 5.0)
    add(s, DiagnosticCode::kFieldDisturbed, Severity::kWarning,
        fmt::format("the dip angle varies by {:.1f} deg (1 sigma) over the paired samples: the "
                    "sensor was moving, or the field was disturbed; the alignment is uncertain",
                    al.dip_spread_deg),
        {{"dip_spread_deg", al.dip_spread_deg}});
  s.alignment = al;
  return s;
}

}  // namespace plumb::calib
