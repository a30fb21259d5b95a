#include "plumb/noise/noise_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::noise {

bool NoiseFitOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(min_edf > 0)) return bad("min_edf must be positive");
  if (iterations < 1) return bad("the noise fit needs at least one iteration");
  if (!(penalty_per_term >= 0)) return bad("penalty_per_term must not be negative");
  if (!(significance > 0)) return bad("significance must be positive");
  return true;
}
namespace {

// σ² = Σ_j c_j f_j(τ), c = (Q², N², B², K², R²).
constexpr double kBiasFactor = 2.0 * 0.69314718055994530942 / kPi;  // 2 ln2 / π = 0.664²

std::array<double, kNumNoiseTerms> basis(double tau) {
  return {3.0 / (tau * tau), 1.0 / tau, kBiasFactor, tau / 3.0, tau * tau / 2.0};
}

double model_avar(const std::array<double, kNumNoiseTerms>& c, double tau) {
  const auto f = basis(tau);
  double s = 0;
  for (int j = 0; j < kNumNoiseTerms; ++j) s += c[j] * f[j];
  return s;
}

}  // namespace

double NoiseCoefficients::adev(double tau_s) const {
  const auto a = as_array();
  std::array<double, kNumNoiseTerms> c;
  for (int j = 0; j < kNumNoiseTerms; ++j) c[j] = a[j] * a[j];
  return std::sqrt(model_avar(c, tau_s));
}

double NoiseCoefficients::white_discrete(double rate_hz) const {
  return white * std::sqrt(rate_hz);
}

double NoiseCoefficients::random_walk_discrete(double rate_hz) const {
  return rate_random_walk / std::sqrt(rate_hz);
}

Eigen::VectorXd nnls_small(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                           double penalty_per_term) {
  const int n = static_cast<int>(A.cols());
  PLUMB_ENSURE(n <= 16, "nnls_small is for a handful of columns");
  PLUMB_ENSURE(A.rows() == b.size(), "A and b disagree in rows");
  // The NNLS optimum is the unconstrained least-squares solution on its own support, so trying
  // every support and keeping the best whose solution is all positive is exact.
  Eigen::VectorXd best = Eigen::VectorXd::Zero(n);
  double best_cost = b.squaredNorm();
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    std::vector<int> cols;
    for (int j = 0; j < n; ++j)
      if (mask & (1u << j)) cols.push_back(j);
    if (static_cast<int>(cols.size()) > A.rows()) continue;
    Eigen::MatrixXd As(A.rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t i = 0; i < cols.size(); ++i)
      As.col(static_cast<Eigen::Index>(i)) = A.col(cols[i]);
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(As);
    if (qr.rank() < As.cols()) continue;
    const Eigen::VectorXd xs = qr.solve(b);
    if ((xs.array() <= 0).any()) continue;
    const double cost =
        (As * xs - b).squaredNorm() + penalty_per_term * static_cast<double>(cols.size());
    if (cost < best_cost) {
      best_cost = cost;
      best.setZero();
      for (std::size_t i = 0; i < cols.size(); ++i)
        best[cols[i]] = xs[static_cast<Eigen::Index>(i)];
    }
  }
  return best;
}

namespace {

using Points = std::vector<const noise::AllanPoint*>;

// The model's one-sided rate spectrum at f, each term scaled so that the Allan filter below
// gives it the variance of basis(): white 2N², random walk K²/(2π²f²), bias instability
// (flicker) B²/(πf), quantization 4π²Q²f²/f_h up to f_h = rate/2; the rate ramp is a
// deterministic trend and adds nothing random.
double model_spectrum(const std::array<double, kNumNoiseTerms>& c, double f, double rate_hz) {
  const double f_h = rate_hz / 2;
  return 4 * kPi * kPi * c[0] * f * f / f_h + 2 * c[1] + c[2] / (kPi * f) +
         c[3] / (2 * kPi * kPi * f * f);
}

// The correlation of the Allan variances at the points' averaging times. Over a long record
// the covariance of the means of two squared filter outputs of one Gaussian process is
// proportional to ∫ |H_i|²|H_j|² S² df, with |H_τ(f)|² ∝ sin⁴(πfτ)/(πfτ)² the Allan filter
// and S the model's spectrum. Neighbouring points of the curve share most of their band, so
// the curve's 40-odd points carry the information of far fewer.
Eigen::MatrixXd allan_correlation(const Points& pts, const std::array<double, kNumNoiseTerms>& c,
                                  double rate_hz) {
  const auto rows = static_cast<Eigen::Index>(pts.size());
  if (!(rate_hz > 0)) rate_hz = 1.0 / pts.front()->tau_s;
  constexpr int kGrid = 3000;
  const double lo = std::log(0.01 / pts.back()->tau_s), hi = std::log(rate_hz / 2);
  const double step = (hi - lo) / (kGrid - 1);
  Eigen::MatrixXd h(rows, kGrid);
  Eigen::VectorXd w(kGrid);
  for (int k = 0; k < kGrid; ++k) {
    const double f = std::exp(lo + step * k);
    const double spectrum = model_spectrum(c, f, rate_hz);
    w[k] = spectrum * spectrum * f * step;  // df = f dln f
    for (Eigen::Index i = 0; i < rows; ++i) {
      const double x = kPi * f * pts[i]->tau_s;
      // sin⁴ by its mean 3/8 where it oscillates faster than the grid resolves.
      const double s4 = x > 30 ? 0.375 : std::pow(std::sin(x), 4);
      h(i, k) = s4 / (x * x);
    }
  }
  const Eigen::MatrixXd cov = h * w.asDiagonal() * h.transpose();
  const Eigen::VectorXd sd = cov.diagonal().cwiseSqrt();
  if (!(sd.minCoeff() > 0) || !sd.allFinite())  // no random term: nothing to correlate
    return Eigen::MatrixXd::Identity(rows, rows);
  return cov.cwiseQuotient(sd * sd.transpose());
}

// Misfit and covariance on the support, with the final weights: s.chi2_per_dof and s.sigma
// from the weighted, column-scaled system (Aw, bw) solved by x, c = x / colnorm on `cols`,
// the rows' errors correlated by `correlation`.
void set_fit_sigma(const Eigen::MatrixXd& Aw, const Eigen::VectorXd& bw, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& colnorm, const std::vector<int>& cols,
                   const Eigen::MatrixXd& correlation, const std::array<double, kNumNoiseTerms>& c,
                   NoiseFitSummary& s) {
  const Eigen::Index rows = Aw.rows(), ncols = Aw.cols();
  double chi2 = 0;
  for (Eigen::Index i = 0; i < rows; ++i) {
    double fit = 0;
    for (Eigen::Index k = 0; k < ncols; ++k) fit += Aw(i, k) * x[k];
    chi2 += (fit - bw[i]) * (fit - bw[i]);
  }
  std::vector<Eigen::Index> support;
  for (Eigen::Index k = 0; k < ncols; ++k)
    if (x[k] > 0) support.push_back(k);
  const double dof = static_cast<double>(rows) - static_cast<double>(support.size());
  s.chi2_per_dof = dof > 0 ? chi2 / dof : 0.0;
  std::array<double, kNumNoiseTerms> sig{};
  if (!support.empty()) {
    Eigen::MatrixXd As(rows, static_cast<Eigen::Index>(support.size()));
    for (std::size_t q = 0; q < support.size(); ++q)
      As.col(static_cast<Eigen::Index>(q)) = Aw.col(support[q]);
    // Each row's error has unit variance; their correlation enters as a sandwich.
    const Eigen::MatrixXd h = (As.transpose() * As).inverse();
    const Eigen::MatrixXd cov =
        h * As.transpose() * correlation * As * h * std::max(1.0, s.chi2_per_dof);
    for (std::size_t q = 0; q < support.size(); ++q) {
      const int j = cols[support[q]];
      const double sd_c =
          std::sqrt(cov(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(q))) /
          colnorm[support[q]];
      // σ(√c) = σ(c) / (2√c).
      sig[j] = sd_c / (2.0 * std::sqrt(c[j]));
    }
  }
  s.sigma = NoiseCoefficients::from_array(sig);
}

// Weighted NNLS on σ²: row i scaled by √(edf_i/2)/σ²_i, so each residual is the relative
// error of σ² in units of its standard deviation (var σ̂² ≈ 2σ⁴/edf). Columns are scaled
// to unit norm, since 3/τ² and τ²/2 differ by ten orders of magnitude over the curve.
// Returns c = (Q², N², B², K², R²); sets the misfit and the 1-sigma in `s`.
std::array<double, kNumNoiseTerms> fit_coefficients(const Points& pts,
                                                    const NoiseFitOptions& options,
                                                    NoiseFitSummary& s) {
  const auto rows = static_cast<Eigen::Index>(pts.size());
  std::vector<int> cols;
  for (int j = 0; j < kNumNoiseTerms; ++j)
    if (options.fit_term[j]) cols.push_back(j);
  const auto ncols = static_cast<Eigen::Index>(cols.size());
  Eigen::VectorXd sigma2_ref(rows);
  for (Eigen::Index i = 0; i < rows; ++i) sigma2_ref[i] = pts[i]->adev * pts[i]->adev;
  std::array<double, kNumNoiseTerms> c{};
  Eigen::MatrixXd Aw(rows, ncols);
  Eigen::VectorXd bw(rows), colnorm(ncols);
  for (int it = 0; it <= std::max(0, options.iterations); ++it) {
    for (Eigen::Index i = 0; i < rows; ++i) {
      const double w = std::sqrt(pts[i]->edf / 2.0) / sigma2_ref[i];
      const auto f = basis(pts[i]->tau_s);
      for (Eigen::Index k = 0; k < ncols; ++k) Aw(i, k) = f[cols[k]] * w;
      bw[i] = pts[i]->adev * pts[i]->adev * w;
    }
    for (Eigen::Index k = 0; k < ncols; ++k) {
      colnorm[k] = Aw.col(k).norm();
      Aw.col(k) /= colnorm[k];
    }
    const Eigen::VectorXd x = nnls_small(Aw, bw, options.penalty_per_term);
    c.fill(0.0);
    for (Eigen::Index k = 0; k < ncols; ++k) c[cols[k]] = x[k] / colnorm[k];
    // Reweight with the model, but never below a tenth of the data (a term at zero would
    // otherwise give a point infinite weight).
    for (Eigen::Index i = 0; i < rows; ++i)
      sigma2_ref[i] = std::max(model_avar(c, pts[i]->tau_s), 0.1 * pts[i]->adev * pts[i]->adev);
    if (it == options.iterations)
      set_fit_sigma(Aw, bw, x, colnorm, cols, allan_correlation(pts, c, s.rate_hz), c, s);
  }
  return c;
}

// Read-offs from the local log-log slopes between neighbouring points.
NoiseReadOff read_off(const Points& pts) {
  NoiseReadOff r;
  double best_w = std::numeric_limits<double>::infinity();
  double best_k = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double slope =
        std::log(pts[i + 1]->adev / pts[i]->adev) / std::log(pts[i + 1]->tau_s / pts[i]->tau_s);
    const double tau = std::sqrt(pts[i]->tau_s * pts[i + 1]->tau_s);
    const double sig = std::sqrt(pts[i]->adev * pts[i + 1]->adev);
    if (std::abs(slope + 0.5) < best_w) {
      best_w = std::abs(slope + 0.5);
      r.white = sig * std::sqrt(tau);
      r.white_tau_s = tau;
    }
    if (slope > 0.25 && std::abs(slope - 0.5) < best_k) {
      best_k = std::abs(slope - 0.5);
      r.rate_random_walk = sig * std::sqrt(3.0 / tau);
      r.rate_random_walk_tau_s = tau;
    }
  }
  const auto* mn = *std::min_element(
      pts.begin(), pts.end(), [](const auto* a, const auto* b) { return a->adev < b->adev; });
  r.min_adev = mn->adev;
  r.min_tau_s = mn->tau_s;
  r.bias_instability = mn->adev / std::sqrt(kBiasFactor);
  return r;
}

NoiseFitSummary fit_noise_once(const noise::AllanCurve& curve, const NoiseFitOptions& options) {
  NoiseFitSummary s;
  s.rate_hz = curve.rate_hz;
  Points pts;
  for (const auto& p : curve.points)
    if (p.edf >= options.min_edf && p.adev > 0 && std::isfinite(p.adev)) pts.push_back(&p);
  if (pts.empty() && !curve.points.empty() &&
      std::all_of(curve.points.begin(), curve.points.end(),
                  [](const noise::AllanPoint& p) { return p.adev == 0; })) {
    // emplace_back: GCC 12 misreads push_back of this literal as out of bounds (-Warray-bounds).
    s.notes.emplace_back("the channel never changes (constant readings): no noise to fit");
    s.tau_max_s = curve.points.back().tau_s;
    s.random_walk_is_bound = true;
    return s;
  }
  if (pts.size() < 3)
    throw DataError(
        fmt::format("only {} usable points on the Allan deviation curve; need a "
                    "longer still recording",
                    pts.size()));
  s.points = pts.size();
  s.tau_max_s = pts.back()->tau_s;

  const std::array<double, kNumNoiseTerms> c = fit_coefficients(pts, options, s);
  std::array<double, kNumNoiseTerms> root{};
  for (int j = 0; j < kNumNoiseTerms; ++j) {
    root[j] = std::sqrt(c[j]);
    s.active[j] = c[j] > 0;
  }
  s.fit = NoiseCoefficients::from_array(root);
  s.read_off = read_off(pts);

  s.random_walk_reported = s.fit.rate_random_walk;
  if (!(s.fit.rate_random_walk > 0)) {
    s.random_walk_is_bound = true;
    s.random_walk_reported = pts.back()->adev * std::sqrt(3.0 / pts.back()->tau_s);
    s.notes.push_back(fmt::format(
        "no rate random walk seen up to tau = {:.4g} s; the random walk given is the bound of "
        "the +1/2 line through the last point (record longer to measure it)",
        s.tau_max_s));
  }
  if (s.chi2_per_dof > 4)
    s.notes.push_back(
        fmt::format("the model fits the curve loosely (chi2/dof = {:.3g}): "
                    "unmodelled noise (temperature, vibration?)",
                    s.chi2_per_dof));
  return s;
}

}  // namespace

NoiseFitSummary fit_noise(const noise::AllanCurve& curve, const NoiseFitOptions& options) {
  // A term must stand out by `significance` standard deviations (its covariance with the
  // correlation of the curve's points, allan_correlation). Otherwise it is dropped (the least
  // significant first) and the rest refitted: over a short record a spurious bias-instability
  // or drift term otherwise soaks up a third of the random walk at the few long-τ points.
  NoiseFitOptions o = options;
  NoiseFitSummary s = fit_noise_once(curve, o);
  if (s.points < 3 || options.significance <= 0) return s;
  for (;;) {
    const auto c = s.fit.as_array(), sd = s.sigma.as_array();
    int worst = -1;
    double worst_z = options.significance;
    for (int j = 0; j < kNumNoiseTerms; ++j) {
      if (j == static_cast<int>(NoiseTerm::kWhite) || !s.active[j]) continue;
      // z of the coefficient c_j = x_j² (x the reported root): σ(c) = 2x·σ(x).
      const double z = sd[j] > 0 ? c[j] / (2.0 * sd[j]) : 0.0;
      if (z < worst_z) {
        worst_z = z;
        worst = j;
      }
    }
    if (worst < 0) break;
    o.fit_term[worst] = false;
    s = fit_noise_once(curve, o);
  }
  return s;
}

}  // namespace plumb::noise
