#include "plumb/calib/thermal_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::calib {

bool ThermalFitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (order < 1 || order > 3) return fail(fmt::format("order must be 1, 2 or 3, not {}", order));
  if (!(window_s > 0)) return fail("window must be positive");
  if (max_windows < 10) return fail("at least 10 windows are needed");
  if (!(min_span_k > 0)) return fail("the narrowest sweep must be positive");
  if (!(still_accel_g > 0) || !(still_gyro_dps > 0)) return fail("still limits must be positive");
  if (!(min_still_fraction > 0 && min_still_fraction <= 1))
    return fail("the still fraction must be in (0, 1]");
  return true;
}

double ThermalAxis::value_at(double t_c, double t_ref_c) const {
  double v = 0, p = 1;
  for (Eigen::Index k = 0; k < coeffs.size(); ++k, p *= t_c - t_ref_c) v += coeffs[k] * p;
  return v;
}

double ThermalAxis::sigma_at(double t_c, double t_ref_c) const {
  Eigen::VectorXd g(coeffs.size());
  double p = 1;
  for (Eigen::Index k = 0; k < g.size(); ++k, p *= t_c - t_ref_c) g[k] = p;
  return std::sqrt(std::max(0.0, g.dot(covariance * g)));
}

namespace {

// One averaging window of the log: its span, temperature, and per sensor and axis the mean and
// the variance of that mean from the window's own scatter (about a straight line in time, so a
// slow drift inside the window is not taken for noise).
struct Window {
  double start = 0, end = 0, temp = 0;
  std::size_t n = 0;
  Eigen::Vector3d accel_mean, accel_var, gyro_mean, gyro_var;
  Eigen::Vector3d accel_sd, gyro_sd;  // of one sample [sensor units]
  bool still = true;
  int interval = -1;
};

struct LineStats {
  double st = 0, stt = 0;
  Eigen::Vector3d sy = Eigen::Vector3d::Zero(), syy = Eigen::Vector3d::Zero(),
                  sty = Eigen::Vector3d::Zero();
  void add(double t, const Eigen::Vector3d& y) {
    st += t;
    stt += t * t;
    sy += y;
    syy += y.cwiseProduct(y);
    sty += t * y;
  }
  // Mean and the variance of one sample about the best straight line.
  void finish(std::size_t n, Eigen::Vector3d& mean, Eigen::Vector3d& sd) const {
    const double dn = static_cast<double>(n);
    mean = sy / dn;
    const double ctt = stt - st * st / dn;
    for (int a = 0; a < 3; ++a) {
      const double cyy = syy[a] - sy[a] * sy[a] / dn, cty = sty[a] - st * sy[a] / dn;
      const double rss = cyy - (ctt > 0 ? cty * cty / ctt : 0.0);
      sd[a] = std::sqrt(std::max(0.0, rss) / std::max(1.0, dn - 2));
    }
  }
};

std::vector<Window> make_windows(const io::ImuLog& log, double length, double accel_to_si,
                                 double gyro_to_si) {
  std::vector<Window> out;
  const std::size_t n = log.size();
  std::size_t i = 0;
  while (i < n) {
    const double t0 = log.t_s[i];
    std::size_t j = i;
    LineStats a, g;
    double temp = 0;
    bool temp_ok = true;
    while (j < n && log.t_s[j] < t0 + length) {
      const double t = log.t_s[j] - t0;
      if (log.has_accel()) a.add(t, log.accel_raw[j] * accel_to_si);
      if (log.has_gyro()) g.add(t, log.gyro_raw[j] * gyro_to_si);
      temp_ok = temp_ok && std::isfinite(log.temp_c[j]);
      temp += log.temp_c[j];
      ++j;
    }
    Window w;
    w.n = j - i;
    w.start = t0 - log.t_s.front();
    w.end = log.t_s[j - 1] - log.t_s.front();
    w.temp = temp / static_cast<double>(w.n);
    if (w.n >= 10 && temp_ok) {
      const double dn = static_cast<double>(w.n);
      w.accel_mean = w.accel_sd = w.gyro_mean = w.gyro_sd = Eigen::Vector3d::Zero();
      if (log.has_accel()) a.finish(w.n, w.accel_mean, w.accel_sd);
      if (log.has_gyro()) g.finish(w.n, w.gyro_mean, w.gyro_sd);
      w.accel_var = w.accel_sd.cwiseProduct(w.accel_sd) / dn;
      w.gyro_var = w.gyro_sd.cwiseProduct(w.gyro_sd) / dn;
      out.push_back(w);
    }
    i = j;
  }
  return out;
}

// The generalised least-squares fit of y = A·beta + walk + white, the white noise's variances
// w known, the bias random walk's intensity q unknown. One q (its restricted maximum
// likelihood) understates the sigma: over one sweep the walk's slow wander is hard to tell
// from the polynomial, and q is as often far too small as too large. So the fit is averaged
// over q on a grid of quarter decades, each point weighted by its restricted likelihood and a
// prior flat in the walk's standard deviation sqrt(q) (the usual weakly informative choice for
// a variance component; flat in log q would favour "no walk" where the data cannot tell): the
// coefficients' covariance is the weighted mean of each q's plus the spread of their estimates.
struct GlsFit {
  Eigen::VectorXd beta, residual;
  Eigen::MatrixXd covariance;
  double q = 0, reduced_chi2 = 0;
};

GlsFit gls_averaged(const Eigen::VectorXd& y, const Eigen::VectorXd& w, const Eigen::MatrixXd& a,
                    const Eigen::MatrixXd& walk, double window_s) {
  const Eigen::Index n = y.size(), p = a.cols();
  const double q0 = w.mean() / window_s;
  std::vector<double> grid;
  for (int k = -20; k <= 16; ++k) grid.push_back(q0 * std::pow(10.0, k / 4.0));
  struct Point {
    double q, ll, chi2;  // ll: log of likelihood times prior mass
    Eigen::VectorXd beta;
    Eigen::MatrixXd covariance;
  };
  std::vector<Point> points;
  for (const double q : grid) {
    Eigen::MatrixXd c = q * walk;
    c.diagonal() += w;
    const Eigen::LLT<Eigen::MatrixXd> llt(c);
    if (llt.info() != Eigen::Success) continue;
    const Eigen::MatrixXd at = llt.matrixL().solve(a);
    const Eigen::VectorXd yt = llt.matrixL().solve(y);
    const Eigen::LDLT<Eigen::MatrixXd> nl(at.transpose() * at);
    Point pt;
    pt.q = q;
    pt.beta = nl.solve(at.transpose() * yt);
    const double rss = (yt - at * pt.beta).squaredNorm();
    pt.chi2 = rss / static_cast<double>(std::max<Eigen::Index>(1, n - p));
    // The restricted log-likelihood, plus the log of the prior's mass at this grid point:
    // density q^(-1/2) times the point's width (proportional to q on a logarithmic grid).
    pt.ll = -0.5 * (2.0 * llt.matrixLLT().diagonal().array().log().sum() +
                    nl.vectorD().array().abs().log().sum() + rss) +
            0.5 * std::log(q);
    pt.covariance = nl.solve(Eigen::MatrixXd::Identity(p, p));
    points.push_back(std::move(pt));
  }
  PLUMB_ENSURE(!points.empty(), "no noise level gave a positive-definite covariance");
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& pt : points) top = std::max(top, pt.ll);
  double total = 0;
  GlsFit f;
  f.beta = Eigen::VectorXd::Zero(p);
  for (const auto& pt : points) total += std::exp(pt.ll - top);
  for (const auto& pt : points) {
    const double wt = std::exp(pt.ll - top) / total;
    f.beta += wt * pt.beta;
    f.q += wt * pt.q;
    f.reduced_chi2 += wt * pt.chi2;
  }
  f.covariance = Eigen::MatrixXd::Zero(p, p);
  for (const auto& pt : points) {
    const double wt = std::exp(pt.ll - top) / total;
    const Eigen::VectorXd d = pt.beta - f.beta;
    f.covariance += wt * (pt.covariance + d * d.transpose());
  }
  // Windows' noise taken from their own scatter may be too small (a filtered sensor's
  // samples are correlated): a misfit larger than the noise explains widens the sigma.
  f.covariance *= std::max(1.0, f.reduced_chi2);
  f.residual = y - a * f.beta;
  return f;
}

// The random walk's covariance between window means, the walk zero at the log's first sample:
// min(mid_i, mid_j) between two windows, start + length/3 within one.
Eigen::MatrixXd walk_structure(const std::vector<const Window*>& ws) {
  const auto n = static_cast<Eigen::Index>(ws.size());
  Eigen::MatrixXd m(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const Window& a = *ws[i];
      const Window& b = *ws[j];
      m(i, j) = i == j ? a.start + (a.end - a.start) / 3.0
                       : std::min(0.5 * (a.start + a.end), 0.5 * (b.start + b.end));
    }
  return m;
}

double rms(const Eigen::VectorXd& v) {
  return std::sqrt(v.squaredNorm() / static_cast<double>(v.size()));
}

ThermalSensor fit_sensor(Sensor sensor, const std::vector<const Window*>& ws, int intervals,
                         const ThermalCalibration& cal, double window_s) {
  ThermalSensor s;
  s.sensor = sensor;
  s.relative = sensor == Sensor::kAccel;
  s.units = sensor == Sensor::kAccel ? "m/s^2" : "rad/s";
  s.intervals = intervals;
  const int order = cal.order;
  const double h = 0.5 * (cal.t_max_c - cal.t_min_c);
  const auto n = static_cast<Eigen::Index>(ws.size());
  const int constants = s.relative ? intervals : 1;
  const int p = constants + order;
  if (n < p + 2) {
    s.refusal = fmt::format("{} still windows for {} parameters", n, p);
    return s;
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, p);
  for (Eigen::Index i = 0; i < n; ++i) {
    a(i, s.relative ? ws[i]->interval : 0) = 1.0;
    const double u = (ws[i]->temp - cal.t_ref_c) / h;
    double pw = u;
    for (int k = 1; k <= order; ++k, pw *= u) a(i, constants + k - 1) = pw;
  }
  const Eigen::MatrixXd walk = walk_structure(ws);
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::VectorXd y(n), w(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      y[i] = s.relative ? ws[i]->accel_mean[axis] : ws[i]->gyro_mean[axis];
      w[i] = s.relative ? ws[i]->accel_var[axis] : ws[i]->gyro_var[axis];
    }
    // A window whose samples are all equal (a coarsely quantised sensor) has no scatter to
    // weigh by: a floor keeps its weight finite.
    const double floor = std::max(1e-12 * w.maxCoeff(), 1e-30);
    for (Eigen::Index i = 0; i < n; ++i) w[i] = std::max(w[i], floor);
    const GlsFit f = gls_averaged(y, w, a, walk, window_s);
    ThermalAxis& ax = s.axes[axis];
    ax.coeffs = Eigen::VectorXd::Zero(order + 1);
    ax.covariance = Eigen::MatrixXd::Zero(order + 1, order + 1);
    // From the fit's scaled temperature u = (T - T_ref)/h back to c_k of (T - T_ref)^k.
    auto col = [&](int k) { return k == 0 ? 0 : constants + k - 1; };
    for (int k = s.relative ? 1 : 0; k <= order; ++k) {
      ax.coeffs[k] = f.beta[col(k)] / std::pow(h, k);
      for (int l = s.relative ? 1 : 0; l <= order; ++l)
        ax.covariance(k, l) = f.covariance(col(k), col(l)) / (std::pow(h, k) * std::pow(h, l));
    }
    // Before: the window means about their constant (one per interval for the accelerometer).
    Eigen::VectorXd before = y;
    for (int c = 0; c < constants; ++c) {
      double sum = 0;
      int cnt = 0;
      for (Eigen::Index i = 0; i < n; ++i)
        if (a(i, c) != 0) sum += y[i], ++cnt;
      for (Eigen::Index i = 0; i < n; ++i)
        if (a(i, c) != 0) before[i] -= sum / cnt;
    }
    ax.rmse_before = rms(before);
    ax.rmse_after = rms(f.residual);
    ax.bias_walk = std::sqrt(f.q);
    ax.reduced_chi2 = f.reduced_chi2;
  }
  s.fitted = true;
  return s;
}

// The factor to m/s^2, from the log's units or the still readings' norm (1 g or 9.8 m/s^2).
std::optional<double> accel_to_si(const io::ImuLog& log, std::string& why) {
  if (!log.has_accel()) {
    why = "the log has no accelerometer";
    return std::nullopt;
  }
  if (log.accel_units) {
    if (*log.accel_units == AccelUnits::kCounts) {
      why = "accelerometer readings in raw counts: the autopilots' polynomials are in m/s^2";
      return std::nullopt;
    }
    return accel_factor(*log.accel_units, AccelUnits::kMetersPerSecond2);
  }
  std::vector<double> norms;
  for (std::size_t i = 0; i < log.size(); i += std::max<std::size_t>(1, log.size() / 1000))
    norms.push_back(log.accel_raw[i].norm());
  std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
  const double m = norms[norms.size() / 2];
  if (m > 0.5 && m < 2.0) return kStandardGravity;
  if (m > 5.0 && m < 20.0) return 1.0;
  why = fmt::format(
      "accelerometer units not stated and its median norm {:.4g} is neither about 1 g nor about "
      "9.8 m/s^2",
      m);
  return std::nullopt;
}

std::optional<double> gyro_to_si(const io::ImuLog& log, std::string& why) {
  if (!log.has_gyro()) {
    why = "the log has no gyroscope";
    return std::nullopt;
  }
  if (!log.gyro_units) {
    why = "gyroscope units not stated (a still gyroscope cannot tell deg/s from rad/s)";
    return std::nullopt;
  }
  if (*log.gyro_units == GyroUnits::kCounts) {
    why = "gyroscope readings in raw counts: the autopilots' polynomials are in rad/s";
    return std::nullopt;
  }
  return gyro_factor(*log.gyro_units, GyroUnits::kRadPerSecond);
}

void mark_still(std::vector<Window>& ws, bool accel, bool gyro, const ThermalFitOptions& o) {
  int interval = -1;
  bool previous_still = false;
  for (auto& w : ws) {
    w.still = (!accel || w.accel_sd.maxCoeff() <= o.still_accel_g * kStandardGravity) &&
              (!gyro || w.gyro_sd.maxCoeff() <= o.still_gyro_dps / kDegPerRad);
    if (w.still && !previous_still) ++interval;
    w.interval = w.still ? interval : -1;
    previous_still = w.still;
  }
}

// The sweep the still windows cover, refused when too narrow for the order.
void check_sweep(const std::vector<const Window*>& still, ThermalCalibration& cal,
                 const ThermalFitOptions& o) {
  cal.t_min_c = cal.t_max_c = still.front()->temp;
  for (const Window* w : still) {
    cal.t_min_c = std::min(cal.t_min_c, w->temp);
    cal.t_max_c = std::max(cal.t_max_c, w->temp);
  }
  cal.t_ref_c = 0.5 * (cal.t_min_c + cal.t_max_c);
  const double span = cal.t_max_c - cal.t_min_c;
  if (span < o.min_span_k)
    throw DataError(fmt::format(
        "{}: the still windows' temperature spans {:.2f} K ({:.2f} .. {:.2f} degC); a thermal "
        "calibration needs a sweep of at least {:.3g} K (a cold start warming up)",
        cal.source, span, cal.t_min_c, cal.t_max_c, o.min_span_k));
  std::vector<long> bins;
  for (const Window* w : still) bins.push_back(std::lround(std::floor(w->temp)));
  std::sort(bins.begin(), bins.end());
  const auto distinct = std::unique(bins.begin(), bins.end()) - bins.begin();
  if (distinct < cal.order + 2)
    throw DataError(fmt::format(
        "{}: the still windows fall in {} distinct 1-K temperature bins; a polynomial of order "
        "{} needs at least {}",
        cal.source, distinct, cal.order, cal.order + 2));
}

}  // namespace

ThermalCalibration fit_thermal(const io::ImuLog& log, const ThermalFitOptions& o) {
  require_valid(o, "thermal fit");
  ThermalCalibration cal;
  cal.source = log.source;
  cal.order = o.order;
  // Some autopilot messages (PX4's sensor_combined, ArduPilot's ACC/GYR) carry no temperature;
  // others of the same log do, and the reader takes those when asked.
  if (!log.has_temp() && !log.imu_source.message.empty())
    throw InputError(fmt::format(
        "{}: {} holds no temperature; a thermal calibration needs the "
        "sensor's temperature beside its readings (PX4 logs it in "
        "sensor_accel and sensor_gyro: read the topic sensor_accel:0 or another instance; "
        "ArduPilot in IMU: read IMU:0 or another instance)",
        log.source, log.imu_source.message));
  if (!log.has_temp())
    throw InputError(log.source +
                         ": no temperature column; a thermal calibration needs the sensor's "
                         "temperature beside its readings",
                     Remedy::kGiveTemperature);
  if (std::none_of(log.temp_c.begin(), log.temp_c.end(), [](double t) { return std::isfinite(t); }))
    throw InputError(log.source + ": the temperature column holds no number",
                     Remedy::kGiveTemperature);
  std::string accel_why, gyro_why;
  const auto ka = accel_to_si(log, accel_why);
  const auto kg = gyro_to_si(log, gyro_why);
  cal.window_s = std::max(o.window_s, log.duration_s() / o.max_windows);
  std::vector<Window> ws = make_windows(log, cal.window_s, ka.value_or(1.0), kg.value_or(1.0));
  if (ws.size() < 10)
    throw DataError(fmt::format(
        "{}: {:.1f} s of samples give {} windows of {:.3g} s with 10 samples or more; a thermal "
        "calibration needs at least 10 (a warm-up of tens of minutes)",
        log.source, log.duration_s(), ws.size(), cal.window_s));
  mark_still(ws, ka.has_value(), kg.has_value(), o);
  std::vector<const Window*> still;
  for (const auto& w : ws)
    if (w.still) still.push_back(&w);
  cal.windows = ws.size();
  cal.still_windows = still.size();
  const double fraction = static_cast<double>(still.size()) / static_cast<double>(ws.size());
  if (fraction < o.min_still_fraction)
    throw DataError(fmt::format(
        "{}: only {} of {} windows of {:.3g} s are still (scatter under {:.3g} g and {:.3g} "
        "deg/s); the sensor moved, and a thermal calibration needs it still",
        log.source, still.size(), ws.size(), cal.window_s, o.still_accel_g, o.still_gyro_dps));
  check_sweep(still, cal, o);
  // Runs of still windows, numbered 0.. in order by mark_still.
  const int intervals = still.back()->interval + 1;

  cal.gyro.sensor = Sensor::kGyro;
  cal.accel.sensor = Sensor::kAccel;
  cal.accel.relative = true;
  if (kg)
    cal.gyro = fit_sensor(Sensor::kGyro, still, intervals, cal, cal.window_s);
  else
    cal.gyro.refusal = gyro_why;
  if (ka)
    cal.accel = fit_sensor(Sensor::kAccel, still, intervals, cal, cal.window_s);
  else
    cal.accel.refusal = accel_why;
  if (!cal.gyro.fitted && !cal.accel.fitted)
    throw DataError(
        fmt::format("{}: neither sensor could be fitted: gyroscope: {}; "
                    "accelerometer: {}",
                    log.source, cal.gyro.refusal, cal.accel.refusal));
  if (still.size() < ws.size())
    cal.diagnostics.push_back(
        {DiagnosticCode::kOther,
         Severity::kNote,
         Sensor::kLog,
         fmt::format("{} of {} windows moved and were left out; {} still interval(s)",
                     ws.size() - still.size(), ws.size(), intervals),
         {{"moving_windows", static_cast<double>(ws.size() - still.size())}}});
  if (cal.gyro.fitted)
    cal.diagnostics.push_back(
        {DiagnosticCode::kGyroBias,
         Severity::kNote,
         Sensor::kGyro,
         "a still gyroscope reads Earth's rate too (up to 7.3e-5 rad/s, 15 deg/h): it is in the "
         "bias, below most MEMS gyroscopes' bias instability",
         {}});
  for (const ThermalSensor* s : {&cal.gyro, &cal.accel})
    if (!s->fitted)
      cal.diagnostics.push_back({DiagnosticCode::kOther,
                                 Severity::kWarning,
                                 s->sensor,
                                 fmt::format("{} not fitted: {}", to_string(s->sensor), s->refusal),
                                 {}});
  return cal;
}

}  // namespace plumb::calib
