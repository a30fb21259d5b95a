#include "plumb/calib/accel_quasi_static.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/core/units.hpp"

namespace plumb::calib {

std::string_view to_string(AccelData d) {
  switch (d) {
    case AccelData::kPoses:
      return "poses";
    case AccelData::kTumble:
      return "tumble";
    case AccelData::kBoth:
      return "both";
    case AccelData::kAuto:
      return "auto";
  }
  return "?";
}

AccelData parse_accel_data(std::string_view name) {
  for (auto d : {AccelData::kPoses, AccelData::kTumble, AccelData::kBoth, AccelData::kAuto})
    if (name == to_string(d)) return d;
  throw InputError(fmt::format("accelerometer data '{}': expected poses, tumble, both or auto",
                               std::string(name)));
}

bool QuasiStaticOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(window_s > 0 && window_s < 10)) return bad("the quasi-static window must be in (0, 10) s");
  if (!(max_shortfall_sigmas > 0)) return bad("max_shortfall_sigmas must be positive");
  if (!(max_rate_dps > 0)) return bad("max_rate_dps must be positive");
  if (min_windows < 9) return bad("min_windows must be at least 9");
  if (!(pose_margin_s >= 0)) return bad("pose_margin_s must be >= 0");
  if (!(reject_sigmas > 1)) return bad("reject_sigmas must exceed 1");
  if (reject_rounds < 1) return bad("reject_rounds must be at least 1");
  if (!(max_weight_ratio > 0)) return bad("max_weight_ratio must be positive");
  if (!(cap_radius_deg > 0 && cap_radius_deg <= 180))
    return bad("cap_radius_deg must be in (0, 180]");
  if (!(max_pose_spread > 1)) return bad("max_pose_spread must exceed 1");
  return true;
}

std::string weight_cap_text(const QuasiStaticSummary& q) {
  if (q.capped > 0 && q.capped + q.rejected < q.quasi_static)
    return fmt::format("weight cap x{:.2f} on the {} near a still pose", q.weight_scale, q.capped);
  return fmt::format("weight cap x{:.2f}", q.weight_scale);
}

// var(a[k+1] − 2a[k] + a[k−1]) = 6σ² for white noise; slow motion adds g·ω²·dt².
Eigen::Vector3d accel_white_noise(const io::ImuLog& log) {
  Eigen::Vector3d var;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> d2;
    d2.reserve(log.size());
    for (std::size_t i = 1; i + 1 < log.size(); ++i)
      d2.push_back(log.accel_raw[i + 1][k] - 2 * log.accel_raw[i][k] + log.accel_raw[i - 1][k]);
    const double s = kMadToSigma * median_abs_deviation(d2);
    var[k] = s * s / 6.0;
  }
  return var;
}

namespace {

// One window of the log: its mean, sample covariance and gyro rate.
struct Window {
  detect::SampleRange range;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  double temp = std::numeric_limits<double>::quiet_NaN();
  double excess = 0.0;  // tr(cov) − tr(noise): the spread the noise does not explain
};

Window summarize(const io::ImuLog& log, std::size_t b, std::size_t e, double noise_trace) {
  Window w;
  w.range = {b, e};
  const double n = static_cast<double>(e - b);
  for (std::size_t i = b; i < e; ++i) w.mean += log.accel_raw[i];
  w.mean /= n;
  for (std::size_t i = b; i < e; ++i) {
    const Eigen::Vector3d d = log.accel_raw[i] - w.mean;
    w.cov += d * d.transpose();
  }
  w.cov /= std::max(1.0, n - 1);
  if (log.has_gyro()) {
    for (std::size_t i = b; i < e; ++i) w.gyro += log.gyro_raw[i];
    w.gyro /= n;
  }
  if (log.has_temp()) {
    double t = 0;
    for (std::size_t i = b; i < e; ++i) t += log.temp_c[i];
    w.temp = t / n;
  }
  w.excess = w.cov.trace() - noise_trace;
  return w;
}

// Non-overlapping windows of window_s, none touching an excluded sample.
std::vector<Window> cut_windows(const io::ImuLog& log, const std::vector<char>& excluded,
                                double window_s, double noise_trace) {
  std::vector<Window> out;
  std::size_t b = 0;
  while (b < log.size()) {
    std::size_t e = b;
    bool clean = true;
    while (e < log.size() && log.t_s[e] < log.t_s[b] + window_s) clean &= !excluded[e++];
    if (clean && e - b >= 5) out.push_back(summarize(log, b, e, noise_trace));
    b = e;
  }
  return out;
}

// The gyro rate [deg/s] of a window, NaN when the units are unknown.
double rate_dps(const io::ImuLog& log, const Eigen::Vector3d& w) {
  if (!log.has_gyro() || !log.gyro_units) return std::numeric_limits<double>::quiet_NaN();
  if (*log.gyro_units == GyroUnits::kDegPerSecond) return w.norm();
  if (*log.gyro_units == GyroUnits::kRadPerSecond) return w.norm() * kDegPerRad;
  return std::numeric_limits<double>::quiet_NaN();
}

std::vector<char> excluded_samples(const io::ImuLog& log,
                                   const std::vector<detect::SampleRange>& exclude,
                                   double margin_s) {
  std::vector<char> ex(log.size(), 0);
  for (const auto& r : exclude) {
    if (r.end <= r.begin) continue;
    const double t0 = log.t_s[r.begin] - margin_s, t1 = log.t_s[r.end - 1] + margin_s;
    auto lo = std::lower_bound(log.t_s.begin(), log.t_s.end(), t0) - log.t_s.begin();
    auto hi = std::upper_bound(log.t_s.begin(), log.t_s.end(), t1) - log.t_s.begin();
    std::fill(ex.begin() + lo, ex.begin() + hi, 1);
  }
  return ex;
}

// A window pinned at the accelerometer's range on some axis (half its samples at the log's
// extreme while another axis shows noise, as detect::saturated_axes judges poses) reads a
// wrong |a|.
bool saturated(const io::ImuLog& log, const detect::SampleRange& r,
               const detect::AccelExtremes& ext) {
  std::array<std::size_t, 3> pinned{0, 0, 0};
  std::array<bool, 3> varies{false, false, false};
  for (std::size_t i = r.begin; i < r.end; ++i)
    for (int k = 0; k < 3; ++k) {
      const double v = log.accel_raw[i][k];
      pinned[k] += v == ext.lo[k] || v == ext.hi[k];
      varies[k] = varies[k] || v != log.accel_raw[r.begin][k];
    }
  for (int k = 0; k < 3; ++k)
    if (2 * pinned[k] >= r.size() && (varies[(k + 1) % 3] || varies[(k + 2) % 3])) return true;
  return false;
}

// Centre and radius of the raw readings: a sphere through the stiller half of the windows.
std::pair<Eigen::Vector3d, double> raw_sphere(const std::vector<Window>& windows) {
  std::vector<double> ex;
  for (const auto& w : windows) ex.push_back(w.excess);
  const double cut = median(ex);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& w : windows)
    if (w.excess <= cut) pts.push_back(w.mean);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (auto s = fit_sphere(pts); s && s->center.allFinite()) c = s->center;
  std::vector<double> r;
  for (const auto& p : pts) r.push_back((p - c).norm());
  return {c, median(r)};
}

}  // namespace

std::vector<detect::StillPose> find_quasi_static(const io::ImuLog& log,
                                                 const std::vector<detect::SampleRange>& exclude,
                                                 const QuasiStaticOptions& o,
                                                 QuasiStaticSummary& summary) {
  return find_quasi_static(log, exclude, o, summary, accel_white_noise(log));
}

std::vector<detect::StillPose> find_quasi_static(const io::ImuLog& log,
                                                 const std::vector<detect::SampleRange>& exclude,
                                                 const QuasiStaticOptions& o,
                                                 QuasiStaticSummary& summary,
                                                 const Eigen::Vector3d& nv) {
  require_valid(o, "quasi-static options");
  if (log.size() < 10) throw DataError(fmt::format("{}: too short for a tumble", log.source));
  const Eigen::Matrix3d N = nv.asDiagonal();
  summary.noise_raw = std::sqrt(nv.mean());
  const auto windows =
      cut_windows(log, excluded_samples(log, exclude, o.pose_margin_s), o.window_s, nv.sum());
  summary.windows = windows.size();
  const detect::AccelExtremes ext = detect::accel_extremes(log);
  std::vector<detect::StillPose> out;
  if (windows.size() >= 9) {
    const auto [c, r] = raw_sphere(windows);
    for (const auto& w : windows) {
      const double n = static_cast<double>(w.range.size());
      const Eigen::Vector3d d = w.mean - c;
      const Eigen::Vector3d u = d.normalized();
      // A vector of fixed norm turning within the window has a mean shorter by
      // excess / 2|a|: corrected, and a third of it kept as its uncertainty.
      const double shortfall = std::max(0.0, w.excess) / (2.0 * r);
      const double noise_var = u.dot(N * u) / n;
      if (!(shortfall <= o.max_shortfall_sigmas * std::sqrt(noise_var))) continue;
      if (saturated(log, w.range, ext)) continue;
      const double rate = rate_dps(log, w.gyro);
      if (std::isfinite(rate) && rate > o.max_rate_dps) continue;
      detect::StillPose p;
      p.range = w.range;
      p.parts = {w.range};
      p.sample_count = w.range.size();
      p.t_begin_s = log.t_s[w.range.begin];
      p.t_end_s = log.t_s[w.range.end - 1];
      p.accel_mean_raw = c + d * std::sqrt(d.squaredNorm() + std::max(0.0, w.excess)) / d.norm();
      const double extra = shortfall / 3.0;
      p.accel_cov_raw = N + n * extra * extra * u * u.transpose();
      p.gyro_mean_raw = w.gyro;
      p.temp_mean_c = w.temp;
      p.quasi_static = true;
      out.push_back(std::move(p));
    }
  }
  summary.quasi_static = out.size();
  if (out.size() < o.min_windows)
    throw DataError(fmt::format(
        "{}: only {} of {} windows of {:g} s are quasi-static (need {}): the motion is too fast "
        "or too shaky; turn the sensor slowly, or hold still poses",
        log.source, out.size(), windows.size(), o.window_s, o.min_windows));
  return out;
}

namespace {

// Scales each window's variance: base covariance plus `extra_raw`² along its direction, all
// times the window's `factor`.
void set_variance(std::vector<detect::StillPose>& windows, const std::vector<Eigen::Matrix3d>& base,
                  double extra_raw, const std::vector<double>& factor,
                  const Eigen::Vector3d& bias) {
  for (std::size_t i = 0; i < windows.size(); ++i) {
    // Along gravity: the direction about the fitted bias (raw counts may be offset by more
    // than |g|).
    const Eigen::Vector3d u = (windows[i].accel_mean_raw - bias).normalized();
    const double n = static_cast<double>(windows[i].sample_count);
    windows[i].accel_cov_raw =
        factor[i] * (base[i] + n * extra_raw * extra_raw * u * u.transpose());
  }
}

void set_variance(std::vector<detect::StillPose>& windows, const std::vector<Eigen::Matrix3d>& base,
                  double extra_raw, double factor, const Eigen::Vector3d& bias) {
  set_variance(windows, base, extra_raw, std::vector<double>(windows.size(), factor), bias);
}

// Whether each window's gravity direction lies within `radius_deg` of a still pose's (both
// about the fitted bias).
std::vector<char> near_a_pose(const std::vector<detect::StillPose>& windows,
                              const std::vector<detect::StillPose>& poses, double radius_deg,
                              const Eigen::Vector3d& bias) {
  const double c = std::cos(radius_deg / kDegPerRad);
  std::vector<Eigen::Vector3d> up;
  for (const auto& p : poses) up.push_back((p.accel_mean_raw - bias).normalized());
  std::vector<char> near(windows.size(), 0);
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const Eigen::Vector3d u = (windows[i].accel_mean_raw - bias).normalized();
    for (const auto& d : up)
      if (u.dot(d) >= c) {
        near[i] = 1;
        break;
      }
  }
  return near;
}

// Variance inflation for correlated residuals z (in time order; runs broken where windows
// are not adjacent): 1 + 2 Σ ρ_k over the initial positive sequence of the autocorrelation.
double correlation_inflation(const std::vector<double>& z,
                             const std::vector<detect::StillPose>& windows, double window_s) {
  const std::size_t n = z.size();
  double z2 = 0;
  for (double v : z) z2 += v * v;
  if (n < 10 || !(z2 > 0)) return 1.0;
  std::vector<int> run(n, 0);
  for (std::size_t i = 1; i < n; ++i)
    run[i] = run[i - 1] + (windows[i].t_begin_s - windows[i - 1].t_begin_s > 1.6 * window_s);
  double tau = 1.0;
  for (std::size_t k = 1; k < std::min<std::size_t>(n / 4, 200); ++k) {
    double s = 0;
    std::size_t pairs = 0;
    for (std::size_t i = 0; i + k < n; ++i)
      if (run[i] == run[i + k]) {
        s += z[i] * z[i + k];
        ++pairs;
      }
    if (pairs < 5) break;
    const double rho = (s / static_cast<double>(pairs)) / (z2 / static_cast<double>(n));
    if (rho < 0.05) break;
    tau += 2 * rho;
  }
  return tau;
}

// Σ 1/σ² of still poses, as the fit weighs them (its cap on long poses left out).
double still_weight(const AccelFitSummary& fit, const std::vector<detect::StillPose>& all) {
  double w = 0;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (!all[i].quasi_static) w += 1.0 / (fit.pose_sigma[i] * fit.pose_sigma[i]);
  return w;
}

// The still poses with their variance scaled by their own fit's χ²/dof (when above 1): the
// windows' χ² (about 1 each) would otherwise dilute the poses' and shrink the covariance.
std::vector<detect::StillPose> scaled_to_their_scatter(std::vector<detect::StillPose> poses,
                                                       const AccelFitOptions& fo,
                                                       QuasiStaticSummary& summary) {
  if (poses.size() <= 9) return poses;
  try {
    summary.pose_scale = std::max(1.0, fit_accel(poses, fo).chi2_per_dof);
  } catch (const DataError&) {
    return poses;  // the joined fit decides
  }
  for (auto& p : poses) p.accel_cov_raw *= summary.pose_scale;
  return poses;
}

std::vector<detect::StillPose> joined(const std::vector<detect::StillPose>& poses,
                                      const std::vector<detect::StillPose>& windows) {
  std::vector<detect::StillPose> all = poses;
  all.insert(all.end(), windows.begin(), windows.end());
  return all;
}

}  // namespace

AccelFitSummary fit_with_quasi_static(const std::vector<detect::StillPose>& still_poses,
                                      std::vector<detect::StillPose> windows,
                                      const AccelFitOptions& fit_options,
                                      const QuasiStaticOptions& o,
                                      std::vector<detect::StillPose>& kept,
                                      QuasiStaticSummary& summary) {
  AccelFitOptions fo = fit_options;
  fo.model = models::AccelModelKind::kLinear;
  const std::vector<detect::StillPose> poses = scaled_to_their_scatter(still_poses, fo, summary);
  const std::size_t np = poses.size();
  std::vector<Eigen::Matrix3d> base;
  for (const auto& w : windows) base.push_back(w.accel_cov_raw);
  double extra_out = 0;  // scatter of |a| the noise does not explain [out units]
  AccelFitSummary fit;
  std::vector<double> r, s;
  for (int round = 0; round < o.reject_rounds; ++round) {
    fit = fit_accel(joined(poses, windows), fo);
    const double k = fit.model.scale.mean();  // out units per input unit
    r.assign(fit.residual_after.begin() + np, fit.residual_after.end());
    s.assign(fit.pose_sigma.begin() + np, fit.pose_sigma.end());
    // The scatter the windows' sigma does not explain, from the mean square of the residuals
    // within 4 robust standard deviations (a MAD alone misjudges light-tailed hand motion).
    const double scale = kMadToSigma * median_abs_deviation(r);
    double rr = 0, ss = 0, m = 0;
    for (std::size_t i = 0; i < r.size(); ++i)
      if (std::abs(r[i]) <= o.reject_sigmas * scale) {
        rr += r[i] * r[i];
        ss += s[i] * s[i] - extra_out * extra_out;
        ++m;
      }
    const double new_extra = m > 0 ? std::sqrt(std::max(0.0, (rr - ss) / m)) : extra_out;
    std::vector<detect::StillPose> keep;
    std::vector<Eigen::Matrix3d> keep_base;
    for (std::size_t i = 0; i < windows.size(); ++i)
      if (std::abs(r[i]) <= o.reject_sigmas * std::hypot(s[i], new_extra)) {
        keep.push_back(windows[i]);
        keep_base.push_back(base[i]);
      }
    const bool settled =
        keep.size() == windows.size() && std::abs(new_extra - extra_out) <= 0.05 * new_extra;
    summary.rejected += windows.size() - keep.size();
    windows = std::move(keep);
    base = std::move(keep_base);
    extra_out = new_extra;
    set_variance(windows, base, extra_out / k, 1.0, fit.model.bias);
    if (settled) break;
  }
  fit = fit_accel(joined(poses, windows), fo);
  std::vector<double> z;
  for (std::size_t i = 0; i < windows.size(); ++i)
    z.push_back(fit.residual_after[np + i] / fit.pose_sigma[np + i]);
  summary.correlation = correlation_inflation(z, windows, o.window_s);
  summary.motion_sigma = extra_out;
  const double k = fit.model.scale.mean();
  set_variance(windows, base, extra_out / k, summary.correlation, fit.model.bias);
  if (np > 0) {
    // The motion never outweighs the still poses.
    fit = fit_accel(joined(poses, windows), fo);
    const double w_still = still_weight(fit, joined(poses, windows));
    const std::vector<char> near = near_a_pose(windows, poses, o.cap_radius_deg, fit.model.bias);
    double w_motion = 0;
    for (std::size_t i = np; i < fit.pose_sigma.size(); ++i)
      if (near[i - np]) w_motion += 1.0 / (fit.pose_sigma[i] * fit.pose_sigma[i]);
    summary.weight_scale = std::max(1.0, w_motion / (o.max_weight_ratio * w_still));
    std::vector<double> factor(windows.size(), summary.correlation);
    for (std::size_t i = 0; i < windows.size(); ++i)
      if (near[i]) factor[i] *= summary.weight_scale;
    set_variance(windows, base, extra_out / k, factor, fit.model.bias);
    summary.capped = static_cast<std::size_t>(std::count(near.begin(), near.end(), 1));
  }
  fit = fit_accel(joined(poses, windows), fo);
  std::vector<double> before(fit.residual_before.begin() + np, fit.residual_before.end());
  std::vector<double> after(fit.residual_after.begin() + np, fit.residual_after.end());
  summary.rmse_before = rms(before);
  summary.rmse_after = rms(after);
  kept = std::move(windows);
  return fit;
}

}  // namespace plumb::calib
