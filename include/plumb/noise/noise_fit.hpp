#pragma once
/// @file
/// The noise terms of one sensor axis from its Allan deviation curve (IEEE Std 952-1997,
/// Annex C; El-Sheimy, Hou and Niu 2008, Table 1):
///
///     σ²(τ) = 3 Q²/τ²  +  N²/τ  +  (2 ln2/π) B²  +  K² τ/3  +  R² τ²/2
///
/// with u the axis' units (rad/s for a gyroscope, m/s² for an accelerometer):
///  - Q quantization noise [u·s],
///  - N white noise, the angle / velocity random walk: a continuous-time density [u/√Hz]
///    (the −1/2 slope line, read at τ = 1 s),
///  - B bias instability [u] (the flat part: σ_min ≈ 0.664·B, √(2 ln2/π) = 0.664),
///  - K rate random walk, the bias random walk: [u/s/√Hz] = [u/√s] (the +1/2 slope line,
///    read at τ = 3 s),
///  - R rate ramp (drift) [u/s] (the +1 slope line).
///
/// Continuous against discrete (Kalibr's wiki, Basalt, OpenVINS): at a sampling rate f the
/// per-sample white noise is σ_d = N·√f [u] and the per-sample bias step σ_bd = K/√f [u].
///
/// The fit is a weighted non-negative least-squares fit of σ² over the whole curve, each point
/// weighted by its equivalent degrees of freedom (var σ̂² ≈ 2σ⁴/edf), iterated so the weights
/// use the model's σ⁴ rather than the noisy data's, with a term kept only when it pays for
/// itself (Akaike's criterion on the weighted χ²). The coefficients' covariance carries the
/// correlation of neighbouring points (docs/noise.md, "The fitted terms' sigma").

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "plumb/noise/allan.hpp"

namespace plumb::noise {

/// The five terms, in the order of the model above.
enum class NoiseTerm : int { kQuantization = 0, kWhite, kBiasInstability, kRateRandomWalk, kDrift };
inline constexpr int kNumNoiseTerms = 5;

/// Coefficients of one axis [see the file comment for each unit]; zero when absent.
struct NoiseCoefficients {
  double quantization = 0;      ///< Q [u·s]
  double white = 0;             ///< N [u/√Hz]
  double bias_instability = 0;  ///< B [u]
  double rate_random_walk = 0;  ///< K [u/s/√Hz]
  double drift = 0;             ///< R [u/s]

  [[nodiscard]] std::array<double, kNumNoiseTerms> as_array() const {
    return {quantization, white, bias_instability, rate_random_walk, drift};
  }
  static NoiseCoefficients from_array(const std::array<double, kNumNoiseTerms>& a) {
    return {a[0], a[1], a[2], a[3], a[4]};
  }
  /// The model's Allan deviation at τ [u].
  [[nodiscard]] double adev(double tau_s) const;
  /// Per-sample white noise σ_d = N·√rate [u].
  [[nodiscard]] double white_discrete(double rate_hz) const;
  /// Per-sample bias random-walk step σ_bd = K/√rate [u].
  [[nodiscard]] double random_walk_discrete(double rate_hz) const;
};

/// The classic read-offs from slope lines, beside the fit (for comparison).
struct NoiseReadOff {
  double white = 0;             ///< N: σ·√τ at the point whose local slope is nearest −1/2
  double white_tau_s = 0;       ///< τ of that point [s]
  double rate_random_walk = 0;  ///< K: σ·√(3/τ) at the point whose slope is nearest +1/2
  double rate_random_walk_tau_s = 0;  ///< τ of that point [s]; 0 when no slope reaches +1/4
  double bias_instability = 0;        ///< B = σ_min / 0.664
  double min_adev = 0;                ///< σ_min [u]
  double min_tau_s = 0;               ///< τ of σ_min [s]
};

struct NoiseFitOptions {
  /// Terms to fit (all five by default); a term switched off is held at zero.
  std::array<bool, kNumNoiseTerms> fit_term = {true, true, true, true, true};
  /// Points with fewer degrees of freedom are left out (too noisy to weigh sensibly) [1].
  double min_edf = 2.0;
  /// Reweighting passes with the model's σ⁴ [1].
  int iterations = 4;
  /// A term is kept only if it lowers the weighted χ² by more than this (Akaike's 2 per
  /// parameter): over a short record K, R and B trade against each other at the few long-τ
  /// points, and the criterion keeps the terms the curve actually shows [1].
  double penalty_per_term = 2.0;
  /// A term other than the white noise is kept only if its coefficient (Q², B², K², R²) is
  /// this many standard deviations from zero, with the correlation of the curve's points in
  /// its covariance; 0 keeps every term the criterion above keeps [1].
  double significance = 3.0;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

struct NoiseFitSummary {
  NoiseCoefficients fit;    ///< weighted NNLS over the whole curve
  NoiseCoefficients sigma;  ///< 1-sigma of each fitted coefficient (0 for a term at zero)
  NoiseReadOff read_off;    ///< slope-line read-offs
  std::array<bool, kNumNoiseTerms> active{};  ///< terms the fit kept above zero
  double rate_hz = 0;                         ///< rate of the curve [Hz]
  double tau_max_s = 0;                       ///< longest τ on the curve [s]
  std::size_t points = 0;                     ///< points used
  double chi2_per_dof = 0;  ///< weighted misfit per degree of freedom (≈1 if the model fits)
  /// True when the fit saw no rate random walk: K is then the bound of the +1/2 line through
  /// the last point, σ(τ_max)·√(3/τ_max), which no real K can exceed much.
  bool random_walk_is_bound = false;
  /// K to report: the fit, or the bound when the curve never turns up [u/s/√Hz].
  double random_walk_reported = 0;
  std::vector<std::string> notes;  ///< what the user should know
};

/// Fits the noise model to one axis' curve. Throws DataError with fewer than 3 usable points.
NoiseFitSummary fit_noise(const noise::AllanCurve& curve, const NoiseFitOptions& options = {});

/// Non-negative least squares min ‖A x − b‖, x ≥ 0, for a handful of columns (exact: every
/// support is tried, up to 16 columns). With `penalty_per_term` > 0 each non-zero entry adds
/// that much to ‖A x − b‖² (an information criterion: a term must pay for itself).
Eigen::VectorXd nnls_small(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                           double penalty_per_term = 0.0);

}  // namespace plumb::noise
