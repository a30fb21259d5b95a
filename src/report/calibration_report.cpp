#include "plumb/report/calibration_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/units.hpp"
#include "plumb/formats/equations.hpp"
#include "plumb/report/calibration_summary.hpp"

namespace plumb::report {
namespace {

constexpr const char* kAxisNames[] = {"x", "y", "z"};

// "m/s^2 per count": the unit of a scale factor.
std::string per(const std::string& out, const std::string& in) {
  return out + " per " + (in == "counts" ? std::string("count") : in);
}

ParameterRow row(std::string name, double value, double sigma, std::string unit,
                 bool has_sigma = true) {
  return {std::move(name), fmt::format("{:.6g}", value),
          has_sigma ? fmt::format("{:.2g}", sigma) : std::string(), std::move(unit)};
}

// Three traces (x, y, z) of a vector series, as envelopes.
TimePlot vector_plot(std::string title, std::string unit, const std::vector<double>& t_s,
                     const std::vector<Eigen::Vector3d>& v, std::size_t max_points) {
  TimePlot p{std::move(title), std::move(unit), {}};
  for (int k = 0; k < 3; ++k) {
    EnvelopeDecimator d(max_points);
    for (std::size_t i = 0; i < v.size() && i < t_s.size(); ++i) d.add(t_s[i], v[i][k]);
    p.traces.push_back(d.finish(kAxisNames[k]));
  }
  return p;
}

void add_accel_tables(ReportData& r, const calib::AccelCalibration& cal) {
  const auto& fit = cal.fit;
  const auto& m = fit.model;
  const std::string in_u(to_string(m.input_units)), out_u(to_string(m.output_units));
  const bool sig = fit.sigma.any();
  ParameterTable t{m.linear()
                       ? std::string("Accelerometer: a = T·S·(a_raw − b)")
                       : fmt::format("Accelerometer: the {} model", models::to_string(m.kind)),
                   {},
                   {}};
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(row(fmt::format("b_{}", kAxisNames[k]), m.bias[k], fit.sigma[k], in_u, sig));
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(row(fmt::format("s_{}", kAxisNames[k]), m.scale[k], fit.sigma[3 + k],
                         per(out_u, in_u), sig));
  const char* tn[] = {"t_yx", "t_zx", "t_zy"};
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(row(tn[k], m.nonorthogonality[k], fit.sigma[6 + k], "1", sig));
  // The extended model's terms.
  const Eigen::VectorXd extra = m.extra_params();
  const bool extra_sig = fit.extra_sigma.size() == extra.size() && fit.extra_sigma.any();
  for (Eigen::Index k = 0; k < extra.size(); ++k) {
    const std::string unit = m.kind == models::AccelModelKind::kQuadratic ? "1/" + out_u
                             : m.kind == models::AccelModelKind::kTemperature
                                 ? (k < 3 ? in_u + "/K" : "1/K")
                                 : "1";
    t.rows.push_back(row(models::extra_param_name(m.kind, static_cast<int>(k)), extra[k],
                         extra_sig ? fit.extra_sigma[k] : 0.0, unit, extra_sig));
  }
  if (m.needs_temperature())
    t.rows.push_back(row("reference temperature", m.reference_temp_c, 0, "degC", false));
  t.rows.push_back(row("|g|", fit.gravity, 0, out_u, false));
  t.rows.push_back(
      row("RMSE of |a| − g before (" + std::string(calib::to_string(fit.before_model)) + ")",
          fit.rmse_before, 0, out_u, false));
  t.rows.push_back(row("RMSE of |a| − g after", fit.rmse_after, 0, out_u, false));
  if (std::isfinite(fit.rmse_held_out))
    t.rows.push_back(row("RMSE held out (leave-one-pose-out)", fit.rmse_held_out, 0, out_u, false));
  t.rows.push_back(row("poses", static_cast<double>(cal.poses.size()), 0, "", false));
  t.rows.push_back(
      row("still threshold (× still start variance)", cal.threshold_factor, 0, "", false));
  t.rows.push_back(row("chi²/dof", fit.chi2_per_dof, 0, "", false));
  t.lines = formats::accel_equations(m);
  r.parameters.push_back(std::move(t));
}

void add_gyro_table(ReportData& r, const calib::GyroCalibration& g, double accel_to_mps2) {
  const auto& m = g.model;
  const std::string in_u(to_string(m.input_units)), out_u(to_string(m.output_units));
  const bool sig = g.sigma.any();
  ParameterTable t{m.g_sensitive()
                       ? "Gyroscope (accelerometer frame): w = M·(w_raw − b_g) − G·a, a in m/s²"
                       : "Gyroscope (accelerometer frame): w = M·(w_raw − b_g)",
                   {},
                   {}};
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(row(fmt::format("b_g{}", kAxisNames[k]), m.bias[k], g.sigma[k], in_u, sig));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      t.rows.push_back(row(fmt::format("M_{}{}", kAxisNames[i], kAxisNames[j]), m.matrix(i, j),
                           g.sigma[3 + 3 * i + j], per(out_u, in_u), sig));
  if (m.g_sensitive())
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        t.rows.push_back(row(fmt::format("G_{}{}", kAxisNames[i], kAxisNames[j]),
                             m.g_sensitivity(i, j), g.g_sensitivity_sigma(i, j),
                             per(out_u, "m/s^2"), true));
  const auto d = m.decompose();
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(
        row(fmt::format("scale {}", kAxisNames[k]), d.scale[k], 0, per(out_u, in_u), false));
  const char* e[] = {"yaw (z)", "pitch (y)", "roll (x)"};
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(row(fmt::format("misalignment {}", e[k]), d.euler_zyx_rad[k] * kDegPerRad, 0,
                         "deg", false));
  t.rows.push_back(row("motions used", static_cast<double>(g.motions_used), 0, "", false));
  t.rows.push_back(
      row(fmt::format("RMS gravity-prediction error before ({})", calib::to_string(g.before_model)),
          g.rms_before_deg, 0, "deg", false));
  t.rows.push_back(row("RMS gravity-prediction error after", g.rms_after_deg, 0, "deg", false));
  t.lines = formats::gyro_equations(m, -1, accel_to_mps2);
  r.parameters.push_back(std::move(t));
}

void add_mag_table(ReportData& r, const calib::MagCalibration& c) {
  const auto& m = c.model;
  const std::string in_u(to_string(m.input_units));
  const bool sig = c.offset_sigma.any();
  ParameterTable t{std::string("Magnetometer") +
                       (m.aligned_to_accelerometer ? " (accelerometer frame)" : "") +
                       ": m = A·(m_raw − h)",
                   {},
                   {}};
  for (int k = 0; k < 3; ++k)
    t.rows.push_back(
        row(fmt::format("h_{}", kAxisNames[k]), m.offset[k], c.offset_sigma[k], in_u, sig));
  // Aligned, the matrix is R_a_m·A and its 1-sigma carries the rotation's error too.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      t.rows.push_back(row(fmt::format("{}_{}{}", m.aligned_to_accelerometer ? "RA" : "A",
                                       kAxisNames[i], kAxisNames[j]),
                           m.matrix(i, j), c.model_matrix_sigma(i, j), per("", in_u).substr(1),
                           sig));
  t.rows.push_back(row("field norm", m.field_norm, 0, "", false));
  t.rows.push_back(
      row("RMSE of |m| − r before (" + std::string(calib::to_string(c.before_model)) + ")",
          c.rmse_before_percent, 0, "%", false));
  t.rows.push_back(row("RMSE of |m| − r after", c.rmse_after_percent, 0, "%", false));
  t.rows.push_back(
      row("spikes beyond the robust threshold", static_cast<double>(c.rejected), 0, "", false));
  t.rows.push_back(row("coverage of directions", 100.0 * c.coverage, 0, "%", false));
  if (c.alignment) {
    t.rows.push_back(row("dip", c.alignment->dip_deg, c.alignment->dip_sigma_deg, "deg", sig));
    const char* rn[] = {"alignment about x", "alignment about y", "alignment about z"};
    // The rotation itself is a matrix, not three angles: its row shows only the 1-sigma.
    if (sig)
      for (int k = 0; k < 3; ++k)
        t.rows.push_back({rn[k], "",
                          fmt::format("{:.2g}", c.alignment->rotation_sigma_rad[k] * kDegPerRad),
                          "deg"});
    t.rows.push_back(
        row("dip spread before alignment", c.alignment->dip_spread_before_deg, 0, "deg", false));
    t.rows.push_back(row("dip spread after", c.alignment->dip_spread_deg, 0, "deg", false));
  }
  r.parameters.push_back(std::move(t));
}

// Indices of `n` samples to draw in a scatter: every k-th, plus each axis' extremes of
// every set in `sets` and the `worst` largest entries of `badness`.
std::vector<std::size_t> thin_indices(std::size_t n, std::size_t max_points,
                                      const std::vector<const std::vector<Eigen::Vector3d>*>& sets,
                                      const std::vector<double>& badness) {
  std::vector<std::size_t> idx;
  const std::size_t step =
      std::max<std::size_t>(1, (n + max_points - 1) / std::max<std::size_t>(1, max_points));
  for (std::size_t i = 0; i < n; i += step) idx.push_back(i);
  for (const auto* s : sets)
    for (int k = 0; k < 3; ++k) {
      auto [lo, hi] = std::minmax_element(
          s->begin(), s->end(), [k](const auto& a, const auto& b) { return a[k] < b[k]; });
      if (lo != s->end()) idx.push_back(static_cast<std::size_t>(lo - s->begin()));
      if (hi != s->end()) idx.push_back(static_cast<std::size_t>(hi - s->begin()));
    }
  std::vector<std::size_t> order(badness.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const std::size_t worst = std::min<std::size_t>(order.size(), 20);
  std::partial_sort(order.begin(), order.begin() + worst, order.end(),
                    [&](std::size_t a, std::size_t b) { return badness[a] > badness[b]; });
  idx.insert(idx.end(), order.begin(), order.begin() + worst);
  std::sort(idx.begin(), idx.end());
  idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  return idx;
}

MagSection mag_section(const io::ImuLog& log, const calib::MagCalibration& cal,
                       const ReportOptions& o) {
  MagSection s;
  s.samples = log.mag_raw.size();
  s.before_model = calib::to_string(cal.before_model);
  s.after_in_accel_frame = cal.model.aligned_to_accelerometer;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 1.0;
  if (const auto sphere = fit_sphere(log.mag_raw)) {
    centre = sphere->center;
    radius = 1.0 / std::sqrt(sphere->shape(0, 0));
  }
  const std::size_t n = log.mag_raw.size();
  std::vector<Eigen::Vector3d> before(n), after(n);
  std::vector<double> badness(n);
  EnvelopeDecimator nb(o.max_points), na(o.max_points);
  for (std::size_t i = 0; i < n; ++i) {
    before[i] = (log.mag_raw[i] - centre) / radius;
    after[i] = cal.model.apply(log.mag_raw[i]) / cal.model.field_norm;
    badness[i] = std::abs(after[i].norm() - 1.0);
    const double t = i < log.mag_t_s.size() ? log.mag_t_s[i] : static_cast<double>(i);
    nb.add(t, before[i].norm());
    na.add(t, after[i].norm());
  }
  for (std::size_t i : thin_indices(n, o.max_scatter_points, {&before, &after}, badness)) {
    s.before.push_back(before[i]);
    s.after.push_back(after[i]);
  }
  s.norm_before = nb.finish("before (" + std::string(calib::to_string(cal.before_model)) + ")");
  s.norm_after = na.finish("after");
  return s;
}

void append(std::vector<std::string>& to, const std::vector<std::string>& from,
            const std::string& prefix = {}) {
  for (const auto& s : from) to.push_back(prefix + s);
}

void append(std::vector<std::string>& to, const Diagnostics& from, Severity severity,
            const std::string& prefix) {
  append(to, messages(from, severity), prefix);
}

// A report section's notes and warnings from a sensor's diagnostics.
void append(ReportData& r, const Diagnostics& from, const std::string& prefix) {
  append(r.warnings, from, Severity::kWarning, prefix);
  append(r.notes, from, Severity::kNote, prefix);
}

}  // namespace

std::vector<Eigen::Vector3d> uncovered_directions(const std::vector<Eigen::Vector3d>& directions,
                                                  const std::vector<Eigen::Vector3d>& grid,
                                                  double radius_deg) {
  const double cos_r = std::cos(radius_deg / kDegPerRad);
  std::vector<Eigen::Vector3d> out;
  for (const auto& g : grid) {
    bool near = false;
    for (const auto& d : directions)
      if (g.dot(d.normalized()) >= cos_r) {
        near = true;
        break;
      }
    if (!near) out.push_back(g);
  }
  return out;
}

bool ReportOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (max_points < 16) return bad("a trace needs at least 16 points");
  if (max_scatter_points < 16) return bad("a scatter plot needs at least 16 points");
  if (!(coverage_radius_deg > 0 && coverage_radius_deg < 180))
    return bad("the coverage radius must be in (0, 180) deg");
  if (coverage_subdivisions < 0 || coverage_subdivisions > 4)
    return bad("coverage_subdivisions must be 0 to 4");
  return true;
}

ReportData calibration_report(const io::ImuLog& log, const calib::AccelCalibration* accel,
                              const calib::GyroCalibration* gyro, const calib::MagCalibration* mag,
                              const ReportOptions& o) {
  require_valid(o, "report options");
  ReportData r;
  r.title = "plumb calibrate: " + log.source;
  r.command = o.command;
  r.version = o.version;
  r.summary.push_back("log: " + log_extent(log));
  append(r.warnings, log.warnings, "read: ");
  append(r.notes, log.decisions, "read: ");

  if (log.has_accel() || log.has_gyro()) {
    LogSection s;
    s.samples = log.size();
    s.t_begin_s = log.t_s.empty() ? 0 : log.t_s.front();
    s.t_end_s = log.t_s.empty() ? 0 : log.t_s.back();
    const std::string acc_u = accel ? std::string(to_string(accel->fit.model.input_units))
                              : log.accel_units ? std::string(to_string(*log.accel_units))
                                                : "raw";
    const std::string gyr_u = gyro             ? std::string(to_string(gyro->model.input_units))
                              : log.gyro_units ? std::string(to_string(*log.gyro_units))
                                               : "raw";
    if (log.has_accel())
      s.plots.push_back(
          vector_plot("Accelerometer, raw", acc_u, log.t_s, log.accel_raw, o.max_points));
    if (log.has_gyro())
      s.plots.push_back(vector_plot("Gyroscope, raw", gyr_u, log.t_s, log.gyro_raw, o.max_points));
    if (accel)
      for (std::size_t i = 0; i < accel->poses.size(); ++i)
        for (const auto& part : accel->poses[i].parts)
          if (part.end > part.begin && part.end <= log.t_s.size())
            s.still.push_back(
                {log.t_s[part.begin], log.t_s[part.end - 1], static_cast<int>(i + 1)});
    r.log = std::move(s);
  }

  if (accel) {
    const auto& fit = accel->fit;
    const std::string out_u(to_string(fit.model.output_units));
    r.summary.push_back(fmt::format(
        "accelerometer: {} poses, threshold {:g} × the still start's variance; RMSE of |a| − g "
        "{:.6g} {} ({}) → {:.6g} {}",
        accel->poses.size(), accel->threshold_factor, fit.rmse_before, out_u,
        calib::to_string(fit.before_model), fit.rmse_after, out_u));
    append(r.warnings, fit.diagnostics, Severity::kWarning, "accelerometer: ");
    append(r.notes, accel->diagnostics, Severity::kNote, "accelerometer: ");
    if (accel->model_choice)
      for (const auto& t : accel->model_choice->trials)
        r.notes.push_back(
            t.fit ? fmt::format("accelerometer model {}: RMSE {:.6g} fitted, {:.6g} held out{}",
                                models::to_string(t.kind), t.fit->rmse_after, t.cv.rmse,
                                t.kind == accel->fit.model.kind ? " (chosen)" : "")
                  : fmt::format("accelerometer model {}: not fitted: {}", models::to_string(t.kind),
                                t.failure));
    if (!fit.residual_after.empty()) {
      PoseResidualSection p;
      p.unit = out_u;
      p.before_model = calib::to_string(fit.before_model);
      p.before = fit.residual_before;
      p.after = fit.residual_after;
      p.rmse_before = fit.rmse_before;
      p.rmse_after = fit.rmse_after;
      r.poses = std::move(p);
      add_accel_tables(r, *accel);
    }
    CoverageSection c;
    c.radius_deg = o.coverage_radius_deg;
    for (const auto& pose : accel->poses)
      c.up.push_back(fit.model.apply(pose.accel_mean_raw, pose.temp_mean_c).normalized());
    const auto grid = icosphere(o.coverage_subdivisions);
    c.grid_directions = grid.size();
    c.missing = uncovered_directions(c.up, grid, o.coverage_radius_deg);
    c.missing_named = fit.missing_orientations;
    r.coverage = std::move(c);
  }

  if (gyro) {
    r.summary.push_back(fmt::format(
        "gyroscope: {} of {} motions used; RMS gravity-prediction error {:.4g} deg ({}) → "
        "{:.4g} deg",
        gyro->motions_used, gyro->motions.size(), gyro->rms_before_deg,
        calib::to_string(gyro->before_model), gyro->rms_after_deg));
    append(r, gyro->diagnostics, "gyroscope: ");
    MotionSection m;
    m.before_model = calib::to_string(gyro->before_model);
    m.rms_before_deg = gyro->rms_before_deg;
    m.rms_after_deg = gyro->rms_after_deg;
    for (const auto& mo : gyro->motions) {
      m.labels.push_back(fmt::format("{}→{}", mo.from_pose + 1, mo.to_pose + 1));
      m.before_deg.push_back(mo.residual_before_deg);
      m.after_deg.push_back(mo.residual_after_deg);
      m.used.push_back(mo.used);
    }
    r.motions = std::move(m);
    add_gyro_table(
        r, *gyro,
        accel ? accel_factor(accel->fit.model.output_units, AccelUnits::kMetersPerSecond2) : 1.0);
  }

  if (mag && log.has_mag()) {
    r.summary.push_back(
        fmt::format("magnetometer: {} samples; RMSE of |m| − r {:.3g} % ({}) → "
                    "{:.3g} %; coverage {:.0f} %",
                    mag->samples, mag->rmse_before_percent, calib::to_string(mag->before_model),
                    mag->rmse_after_percent, 100.0 * mag->coverage));
    append(r, mag->diagnostics, "magnetometer: ");
    r.mag = mag_section(log, *mag, o);
    add_mag_table(r, *mag);
  }
  return r;
}

ReportData calibration_report(const io::ImuLog& log, const calib::CalibrationResult& result,
                              const ReportOptions& options) {
  return calibration_report(log, result.accel ? &*result.accel : nullptr,
                            result.gyro ? &*result.gyro : nullptr,
                            result.mag ? &*result.mag : nullptr, options);
}

void StreamedTraces::add(std::size_t index, const double* values, std::size_t channels) {
  if (channels_.empty()) channels_.assign(channels, EnvelopeDecimator(max_points_));
  for (std::size_t c = 0; c < channels && c < channels_.size(); ++c)
    channels_[c].add(static_cast<double>(index), values[c]);
}

ReportData noise_report(const noise::NoiseAnalysis& a, const ReportOptions& o,
                        const StreamedTraces* traces) {
  require_valid(o, "report options");
  ReportData r;
  r.title = "plumb noise: " + a.source;
  r.command = o.command;
  r.version = o.version;
  r.summary.push_back(fmt::format("log: {} ({} samples, {:.6g} Hz, {:.1f} s{})", a.source,
                                  a.samples, a.rate_hz, a.duration_s,
                                  a.segments > 1 ? fmt::format(", {} pieces", a.segments) : ""));
  append(r.warnings, a.warnings);
  append(r.notes, a.decisions);
  for (const auto& ax : a.axes) append(r.notes, ax.fit.notes, ax.name + ": ");

  if (traces && !traces->channels().empty() && a.rate_hz > 0) {
    LogSection s;
    s.samples = a.samples;
    s.t_end_s = static_cast<double>(a.samples) / a.rate_hz;
    // Each axis about its own mean: still, the accelerometer's axes sit up to g apart (and a
    // gyro's by its biases), and on one scale x's and y's noise would be flat lines beside z.
    TimePlot acc{"Accelerometer, each axis less its mean", "m/s^2", {}},
        gyr{"Gyroscope, each axis less its mean", "rad/s", {}};
    for (std::size_t c = 0; c < a.axes.size() && c < traces->channels().size(); ++c) {
      const auto& axis = a.axes[c];
      Series sr = traces->channels()[c].finish(axis.name.substr(axis.name.size() - 1));
      for (double& t : sr.t_s) t /= a.rate_hz;
      if (!sr.value.empty()) {
        double mean = 0;
        for (double v : sr.value) mean += v;
        mean /= static_cast<double>(sr.value.size());
        for (double& v : sr.value) v -= mean;
        sr.name = fmt::format("{} − {:.6g}", sr.name, mean);
      }
      (axis.gyro ? gyr : acc).traces.push_back(std::move(sr));
    }
    if (!acc.traces.empty()) s.plots.push_back(std::move(acc));
    if (!gyr.traces.empty()) s.plots.push_back(std::move(gyr));
    r.log = std::move(s);
  }

  r.allan = AllanSection{a.axes};
  for (const auto& ax : a.axes) {
    const auto& f = ax.fit;
    ParameterTable t{ax.name + " (u = " + ax.unit + ")", {}, {}};
    t.rows.push_back(row("N white noise density", f.fit.white, f.sigma.white, "u/√Hz"));
    t.rows.push_back(
        row("B bias instability", f.fit.bias_instability, f.sigma.bias_instability, "u"));
    t.rows.push_back(row(f.random_walk_is_bound ? "K rate random walk (bound, no +1/2 slope seen)"
                                                : "K rate random walk",
                         f.random_walk_reported, f.sigma.rate_random_walk, "u/s/√Hz"));
    if (f.fit.quantization > 0)
      t.rows.push_back(row("Q quantization", f.fit.quantization, f.sigma.quantization, "u·s"));
    if (f.fit.drift > 0) t.rows.push_back(row("R rate ramp", f.fit.drift, f.sigma.drift, "u/s"));
    t.rows.push_back(row("σ(τ = 1 s)", ax.adev_1s, 0, "u", false));
    t.rows.push_back(row(fmt::format("read-off N (τ = {:.3g} s)", f.read_off.white_tau_s),
                         f.read_off.white, 0, "u/√Hz", false));
    t.rows.push_back(row(fmt::format("read-off B (σ_min at τ = {:.4g} s)", f.read_off.min_tau_s),
                         f.read_off.bias_instability, 0, "u", false));
    if (f.read_off.rate_random_walk_tau_s > 0)
      t.rows.push_back(
          row(fmt::format("read-off K (τ = {:.4g} s)", f.read_off.rate_random_walk_tau_s),
              f.read_off.rate_random_walk, 0, "u/s/√Hz", false));
    t.rows.push_back(
        row("σ_d = N·√rate (per sample)", f.fit.white_discrete(a.rate_hz), 0, "u", false));
    t.rows.push_back(row("chi²/dof", f.chi2_per_dof, 0, "", false));
    r.parameters.push_back(std::move(t));
  }
  return r;
}

}  // namespace plumb::report
