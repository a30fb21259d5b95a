// Noise-term fit: exact on a model curve, and recovery of known white noise and bias random
// walk from a simulated two-hour still recording.

#include "plumb/noise/noise_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "noise/still_noise.hpp"
#include "plumb/core/error.hpp"
#include "plumb/noise/noise_analysis.hpp"

namespace plumb::noise {
namespace {

AllanCurve model_curve(const NoiseCoefficients& c, double rate, std::size_t n) {
  AllanCurve curve;
  curve.rate_hz = rate;
  for (std::size_t m : log_spaced_cluster_sizes(n / 10, 10)) {
    AllanPoint p;
    p.m = m;
    p.tau_s = static_cast<double>(m) / rate;
    p.adev = c.adev(p.tau_s);
    p.edf = overlapping_adev_edf(n, m);
    p.clusters = static_cast<double>(n / m);
    adev_interval(p.adev, p.edf, 0.683, p.adev_lo, p.adev_hi);
    curve.points.push_back(p);
  }
  return curve;
}

TEST(NoiseFit, NnlsClampsANegativeComponentAndIsExactOtherwise) {
  Eigen::MatrixXd A(4, 2);
  A << 1, 0, 0, 1, 1, 1, 1, -1;
  // Unconstrained solution has x1 < 0; NNLS puts it at zero.
  const Eigen::VectorXd b = A * Eigen::Vector2d(2.0, -1.0);
  const Eigen::VectorXd x = nnls_small(A, b);
  EXPECT_GT(x[0], 0);
  EXPECT_EQ(x[1], 0);
  const Eigen::VectorXd y = nnls_small(A, A * Eigen::Vector2d(2.0, 3.0));
  EXPECT_NEAR(y[0], 2.0, 1e-12);
  EXPECT_NEAR(y[1], 3.0, 1e-12);
}

TEST(NoiseFit, RecoversEveryTermOfAnExactModelCurve) {
  NoiseCoefficients truth;
  truth.quantization = 2e-5;
  truth.white = 1e-3;
  truth.bias_instability = 2e-4;
  truth.rate_random_walk = 2e-5;
  truth.drift = 3e-7;
  const auto fit = fit_noise(model_curve(truth, 200.0, 40'000'000));
  EXPECT_NEAR(fit.fit.quantization / truth.quantization, 1.0, 1e-6);
  EXPECT_NEAR(fit.fit.white / truth.white, 1.0, 1e-6);
  EXPECT_NEAR(fit.fit.bias_instability / truth.bias_instability, 1.0, 1e-6);
  EXPECT_NEAR(fit.fit.rate_random_walk / truth.rate_random_walk, 1.0, 1e-6);
  EXPECT_NEAR(fit.fit.drift / truth.drift, 1.0, 1e-6);
  EXPECT_FALSE(fit.random_walk_is_bound);
  EXPECT_NEAR(fit.chi2_per_dof, 0.0, 1e-9);
}

TEST(NoiseFit, ReadOffsSitOnTheSlopeLines) {
  NoiseCoefficients truth;
  truth.white = 1e-3;
  truth.rate_random_walk = 1e-5;
  const auto fit = fit_noise(model_curve(truth, 100.0, 100'000'000));
  // Far from the crossover (τ_c = √3 N/K ≈ 170 s) each line alone holds within a few %.
  EXPECT_NEAR(fit.read_off.white / truth.white, 1.0, 0.02);
  EXPECT_NEAR(fit.read_off.rate_random_walk / truth.rate_random_walk, 1.0, 0.05);
  // The minimum of white + rate random walk is at the crossover, σ_min = √2·N/√τ_c.
  EXPECT_NEAR(fit.read_off.min_tau_s, std::sqrt(3.0) * 1e-3 / 1e-5, 0.15 * 173);
}

TEST(NoiseFit, WhiteOnlyCurveReportsTheRandomWalkAsABound) {
  NoiseCoefficients truth;
  truth.white = 1e-3;
  const auto fit = fit_noise(model_curve(truth, 100.0, 60'000));
  EXPECT_NEAR(fit.fit.white / truth.white, 1.0, 1e-6);
  EXPECT_TRUE(fit.random_walk_is_bound);
  EXPECT_GT(fit.random_walk_reported, 0);
  EXPECT_FALSE(fit.notes.empty());
}

TEST(NoiseFit, TooFewPointsIsADataError) {
  AllanCurve c;
  c.rate_hz = 100;
  c.points.resize(2);
  for (std::size_t i = 0; i < 2; ++i) {
    c.points[i].m = i + 1;
    c.points[i].tau_s = 0.01 * static_cast<double>(i + 1);
    c.points[i].adev = 1.0;
    c.points[i].edf = 100;
  }
  EXPECT_THROW((void)fit_noise(c), DataError);
}

// Two hours at 200 Hz, six axes with known continuous-time densities, through the library in
// process (no text), as analyze_still_log does after reading.
//
// Tolerances from the number of independent averages K = N/m (relative error of one σ̂ about
// 1/√(2(K − 1)), IEEE Std 952 C.2):
//  - white noise N is pinned by the short τ: at τ = 1 s (m = 200) K = 7200, 0.8 % per point,
//    and the fit pools many such points: 5 % is more than 5 sigma;
//  - the random walk K is pinned by τ from ~100 s to the longest, 720 s, where K = 72 .. 10
//    (8 % .. 24 % per point); the points are strongly correlated, leaving 2–3 independent
//    ones, so about 12 %: 25 % is 2 sigma. Over seeds 11–18 (next test) every K lies within
//    −32 .. +18 % and their mean within a few per cent, so this fixed seed is typical.
sim::StillOptions two_hours(std::uint64_t seed) {
  sim::StillOptions o;
  o.seed = seed;
  o.rate_hz = 200;
  o.duration_s = 2 * 3600;
  o.accel_noise_density << 1.5e-3, 2.0e-3, 1.2e-3;  // m/s^2/sqrt(Hz)
  o.accel_bias_walk << 1e-4, 2e-4, 1.5e-4;          // m/s^3/sqrt(Hz)
  o.gyro_noise_density << 1.5e-4, 1.0e-4, 2.0e-4;   // rad/s/sqrt(Hz)
  o.gyro_bias_walk << 4e-6, 3e-6, 6e-6;             // rad/s^2/sqrt(Hz)
  return o;
}

// The random walk is not biased by terms the curve does not have: over eight records the mean
// error of the 48 K's is within 6 % (each K scatters by ~12 %, so the mean by ~2 %). Before the
// significance test on the extra terms, a spurious bias-instability or drift term took up to
// half of K at the few long-τ points and the mean sat near −10 %.
TEST(NoiseFit, RandomWalkIsUnbiasedOverSeeds) {
  double sum = 0, worst = 0;
  int n = 0;
  for (std::uint64_t seed = 11; seed <= 18; ++seed) {
    const auto o = two_hours(seed);
    const auto axes = test::analyze_still(o);
    for (int i = 0; i < 6; ++i) {
      const double k_true = i < 3 ? o.accel_bias_walk[i] : o.gyro_bias_walk[i - 3];
      const double e = axes[i].fit.random_walk_reported / k_true - 1;
      sum += e;
      worst = std::max(worst, std::abs(e));
      ++n;
    }
  }
  std::printf("random walk over 8 seeds x 6 axes: mean error %+.1f %%, worst %.1f %%\n",
              100 * sum / n, 100 * worst);
  EXPECT_LT(std::abs(sum / n), 0.06);
  EXPECT_LT(worst, 0.40);
}

// The reported sigmas are true: over 16 simulated hours at 100 Hz (96 axes, the white noise
// and the walk of each clearly on the curve) N and K each lie within 2 of their sigma of the
// truth for 95.4 % of the axes (binomial: 91.6 of 96, SD 2.05; bound at 3 SD, 86) and their
// mean z² is 1 (chi-square over 96: SD 0.144; bounds at 3 SD). Taken as independent points,
// the fit's sigmas held N within 2 sigma for 55 axes and K for 31.
TEST(NoiseFit, SigmasCoverTheTruth) {
  int within[2] = {0, 0}, n = 0;
  double z2[2] = {0, 0};
  for (std::uint64_t seed = 21; seed <= 36; ++seed) {
    const sim::StillOptions o = test::hour_at_100hz(seed);
    const auto axes = test::analyze_still(o);
    for (int i = 0; i < 6; ++i) {
      const auto& f = axes[static_cast<std::size_t>(i)].fit;
      ASSERT_FALSE(f.random_walk_is_bound) << seed << " " << i;
      const double truth[2] = {i < 3 ? o.accel_noise_density[i] : o.gyro_noise_density[i - 3],
                               i < 3 ? o.accel_bias_walk[i] : o.gyro_bias_walk[i - 3]};
      const double fit[2] = {f.fit.white, f.fit.rate_random_walk};
      const double sigma[2] = {f.sigma.white, f.sigma.rate_random_walk};
      for (int k = 0; k < 2; ++k) {
        ASSERT_GT(sigma[k], 0) << seed << " " << i;
        const double z = (fit[k] - truth[k]) / sigma[k];
        within[k] += std::abs(z) < 2;
        z2[k] += z * z;
      }
      ++n;
    }
  }
  std::printf(
      "over %d axes: N within 2 sigma %d, mean z^2 %.2f; K within 2 sigma %d, mean z^2 %.2f\n", n,
      within[0], z2[0] / n, within[1], z2[1] / n);
  for (int k = 0; k < 2; ++k) {
    EXPECT_GE(within[k], 86) << "NK"[k];
    EXPECT_GT(z2[k] / n, 1 - 3 * 0.144) << "NK"[k];
    EXPECT_LT(z2[k] / n, 1 + 3 * 0.144) << "NK"[k];
  }
}

TEST(NoiseFit, TwoHourSimulationRecoversDensityAndRandomWalk) {
  const auto o = two_hours(4);
  const auto axes = test::analyze_still(o);
  ASSERT_EQ(axes.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const double n_true = i < 3 ? o.accel_noise_density[i] : o.gyro_noise_density[i - 3];
    const double k_true = i < 3 ? o.accel_bias_walk[i] : o.gyro_bias_walk[i - 3];
    const auto& f = axes[i].fit;
    EXPECT_NEAR(f.fit.white / n_true, 1.0, 0.05) << axes[i].name;
    EXPECT_FALSE(f.random_walk_is_bound) << axes[i].name;
    EXPECT_NEAR(f.random_walk_reported / k_true, 1.0, 0.25) << axes[i].name;
    // σ(1 s) of white + random walk: √(N² + K²/3).
    EXPECT_NEAR(axes[i].adev_1s / std::sqrt(n_true * n_true + k_true * k_true / 3), 1.0, 0.03)
        << axes[i].name;
    std::printf("%s: N %.4g (true %.4g, %+.2f %%)  K %.4g (true %.4g, %+.1f %%)\n",
                axes[i].name.c_str(), f.fit.white, n_true, 100 * (f.fit.white / n_true - 1),
                f.random_walk_reported, k_true, 100 * (f.random_walk_reported / k_true - 1));
  }
}

}  // namespace
}  // namespace plumb::noise
