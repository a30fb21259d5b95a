// The extended accelerometer models (quadratic, asymmetric, temperature), their uncertainty
// and the choice among them by leave-one-pose-out cross-validation.

#include "plumb/calib/accel_model_choice.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "calib/accel_fit_detail.hpp"
#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "plumb/sim/protocol_simulator.hpp"

namespace plumb::calib {
namespace {

using models::AccelModel;
using models::AccelModelKind;

// The seed's accelerometer in counts (16384 per g), with the given extended effect.
AccelModel truth(AccelModelKind kind) {
  AccelModel m;
  m.kind = kind;
  m.input_units = AccelUnits::kCounts;
  m.output_units = AccelUnits::kG;
  m.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) / 16384.0;
  m.bias << 15, -85, 223;
  m.nonorthogonality << -0.0156, 0.0531, 0.0034;
  switch (kind) {
    case AccelModelKind::kQuadratic:
      m.quadratic << 0.003, -0.002, 0.004;  // per g: 0.2-0.4 % of the reading at 1 g
      break;
    case AccelModelKind::kAsymmetric:
      m.asymmetry << 0.002, -0.003, 0.0015;
      break;
    case AccelModelKind::kTemperature:
      m.reference_temp_c = 30.0;
      m.bias_temp << 8.0, -6.0, 10.0;  // counts/K: about 0.5 mg/K
      m.scale_temp << 2e-4, -1.5e-4, 1e-4;
      break;
    case AccelModelKind::kLinear:
      break;
  }
  return m;
}

// 30 poses of 4 s after a 30 s still start at 100 Hz, 150 ug/sqrt(Hz); a warm-up from 22 to
// 34 degC (tau 60 s) when `warm_up`.
sim::ProtocolOptions protocol(const AccelModel& accel, std::uint64_t seed, bool warm_up) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.poses = 30;
  o.rate_hz = 100;
  o.still_start_s = 30;
  o.hold_s = 4;
  o.move_s = 2;
  o.accel = accel;
  o.accel_noise_density = 150e-6;
  o.with_gyro = false;
  o.shuffle_poses = true;
  if (warm_up) {
    o.temp_start_c = 22.0;
    o.temp_end_c = 34.0;
    o.temp_tau_s = 60.0;
  }
  return o;
}

// The truth referred to the fitted model's reference temperature: the temperature model
// refers its bias and scale to its own (the poses' mean temperature), not to the truth's.
AccelModel at_reference_of(const AccelModel& truth, const AccelModel& fitted) {
  AccelModel t = truth;
  if (truth.kind != AccelModelKind::kTemperature) return t;
  const double shift = fitted.reference_temp_c - truth.reference_temp_c;
  t.bias += truth.bias_temp * shift;
  t.scale = truth.scale.cwiseProduct(Eigen::Vector3d::Ones() + truth.scale_temp * shift);
  t.reference_temp_c = fitted.reference_temp_c;
  return t;
}

AccelCalibrationOptions options(AccelModelKind kind) {
  AccelCalibrationOptions o;
  o.input_units = AccelUnits::kCounts;
  o.output_units = AccelUnits::kG;
  o.fit.model = kind;
  return o;
}

// A held-out refit (hand-rolled Levenberg–Marquardt from the full fit) lands on the minimum
// Ceres finds from the same start with its tightest tolerances, for every model kind.
TEST(AccelCrossValidation, HeldOutRefitsMatchCeres) {
  for (auto kind : {AccelModelKind::kLinear, AccelModelKind::kQuadratic,
                    AccelModelKind::kAsymmetric, AccelModelKind::kTemperature}) {
    const bool warm = kind == AccelModelKind::kTemperature;
    const auto rec = sim::simulate_protocol(protocol(truth(kind), 3, warm));
    const auto cal = calibrate_accel(rec.log, options(kind));
    AccelFitOptions fo;
    fo.input_units = AccelUnits::kCounts;
    fo.output_units = AccelUnits::kG;
    fo.model = kind;
    const AccelFitSummary full = fit_accel(cal.poses, fo);
    auto terms = detail::norm_terms(cal.poses, full.model, full.pose_sigma);
    double worst = 0;
    for (std::size_t j = 0; j < terms.size(); j += 5) {
      terms[j].included = false;
      const auto fast = detail::solve_norm(terms, full.model, full.gravity, 100, false, true);
      const auto ceres = detail::solve_norm(terms, full.model, full.gravity, 100, false);
      terms[j].included = true;
      EXPECT_TRUE(fast.converged) << models::to_string(kind) << " pose " << j;
      const auto predict = [&](const AccelModel& m) {
        return m.apply(cal.poses[j].accel_mean_raw, cal.poses[j].temp_mean_c).norm();
      };
      worst = std::max(worst, std::abs(predict(fast.model) - predict(ceres.model)));
    }
    // The poses' noise is ~1e-4 g: agreement to 1e-9 g is the same minimum.
    EXPECT_LT(worst, 1e-9) << models::to_string(kind);
  }
}

TEST(AccelModelKinds, InvertUndoesApplyForEveryModel) {
  for (auto kind : {AccelModelKind::kLinear, AccelModelKind::kQuadratic,
                    AccelModelKind::kAsymmetric, AccelModelKind::kTemperature}) {
    const AccelModel m = truth(kind);
    for (const Eigen::Vector3d f : {Eigen::Vector3d(0.3, -0.8, 0.52), Eigen::Vector3d(-1, 0, 0),
                                    Eigen::Vector3d(0.001, -0.0004, 0.99999)}) {
      const Eigen::Vector3d raw = m.invert(f, 27.5);
      EXPECT_LT((m.apply(raw, 27.5) - f).norm(), 1e-12) << models::to_string(kind);
    }
  }
}

TEST(AccelModelKinds, AsymmetricScaleDiffersAboveAndBelowZero) {
  const AccelModel m = truth(AccelModelKind::kAsymmetric);
  AccelModel plain = m;
  plain.kind = AccelModelKind::kLinear;
  // Along x only (T leaves the x axis alone): +1 g reads s(1+a), -1 g reads s(1-a).
  const Eigen::Vector3d up = plain.invert(Eigen::Vector3d(1, 0, 0), kNoTemperature);
  const Eigen::Vector3d down = plain.invert(Eigen::Vector3d(-1, 0, 0), kNoTemperature);
  EXPECT_NEAR(m.apply(up, kNoTemperature)[0], 1.0 + 0.002, 1e-9);
  EXPECT_NEAR(m.apply(down, kNoTemperature)[0], -(1.0 - 0.002), 1e-9);
  // Smooth through zero: the slope at zero is the plain scale's.
  const Eigen::Vector3d zero = plain.invert(Eigen::Vector3d::Zero(), kNoTemperature);
  const Eigen::Vector3d dx(1.0, 0, 0);
  EXPECT_NEAR((m.apply(zero + dx, kNoTemperature)[0] - m.apply(zero - dx, kNoTemperature)[0]) / 2.0,
              m.scale[0], 1e-9);
}

// Each effect: its model recovers the extra terms within 4 sigma, the nine within 4 sigma,
// and auto chooses it.
class ExtendedEffect : public ::testing::TestWithParam<AccelModelKind> {};

TEST_P(ExtendedEffect, MatchingModelRecoversItAndAutoChoosesIt) {
  const AccelModelKind kind = GetParam();
  const bool warm = kind == AccelModelKind::kTemperature;
  const AccelModel t = truth(kind);
  // Seed 1. (Over 80 seeds of the quadratic model 95.7 % of the errors fall within 2 sigma
  // and 4 of 948 beyond 3; an unlucky seed can put b_y and q_y, which the poses tie
  // together, both beyond 4 sigma.)
  const auto rec = sim::simulate_protocol(protocol(t, 1, warm));
  const auto cal = calibrate_accel(rec.log, options(kind));
  ASSERT_EQ(cal.fit.model.kind, kind);
  const Eigen::VectorXd e = cal.fit.model.extra_params() - t.extra_params();
  ASSERT_EQ(cal.fit.extra_sigma.size(), e.size());
  for (Eigen::Index k = 0; k < e.size(); ++k) {
    EXPECT_GT(cal.fit.extra_sigma[k], 0) << k;
    EXPECT_LT(std::abs(e[k]), 4 * cal.fit.extra_sigma[k])
        << models::extra_param_name(kind, static_cast<int>(k)) << " error " << e[k] << " sigma "
        << cal.fit.extra_sigma[k];
  }
  const AccelModel::Params err =
      cal.fit.model.params() - at_reference_of(t, cal.fit.model).params();
  for (int k = 0; k < 9; ++k)
    EXPECT_LT(std::abs(err[k]), 4 * cal.fit.sigma[k] + (warm && k >= 3 && k < 6 ? 1e-12 : 0))
        << "parameter " << k;
  // Held-out poses are predicted near the noise: the model is the truth's.
  EXPECT_LT(cal.fit.rmse_held_out, 3e-4);

  auto automatic = options(AccelModelKind::kLinear);
  automatic.choose_model = true;
  const auto chosen = calibrate_accel(rec.log, automatic);
  ASSERT_TRUE(chosen.model_choice);
  EXPECT_EQ(chosen.fit.model.kind, kind)
      << report::accel_model_choice_table(*chosen.model_choice, "g");
  // linear cannot describe the effect: its held-out RMSE is far worse.
  EXPECT_GT(chosen.model_choice->trials.front().cv.rmse, 2 * chosen.fit.rmse_held_out)
      << report::accel_model_choice_table(*chosen.model_choice, "g");
}

INSTANTIATE_TEST_SUITE_P(AccelExtendedModels, ExtendedEffect,
                         ::testing::Values(AccelModelKind::kQuadratic, AccelModelKind::kAsymmetric,
                                           AccelModelKind::kTemperature),
                         [](const auto& info) {
                           return std::string(models::to_string(info.param));
                         });

TEST(AccelExtendedModels, AutoKeepsSeed9WithoutAnExtendedEffect) {
  // Ten recordings of the plain linear sensor, warming up (so temperature is a candidate too).
  int kept = 0;
  std::string tables;
  for (std::uint64_t seed = 31; seed < 41; ++seed) {
    const auto rec = sim::simulate_protocol(protocol(truth(AccelModelKind::kLinear), seed, true));
    auto o = options(AccelModelKind::kLinear);
    o.choose_model = true;
    const auto cal = calibrate_accel(rec.log, o);
    ASSERT_TRUE(cal.model_choice);
    ASSERT_EQ(cal.model_choice->trials.size(), 4u);
    for (const auto& t : cal.model_choice->trials) EXPECT_TRUE(t.fit) << t.failure;
    if (cal.fit.model.kind == AccelModelKind::kLinear)
      ++kept;
    else
      tables += report::accel_model_choice_table(*cal.model_choice, "g");
  }
  // The rule's false-choice rate is a few percent per recording: all ten, or nine, keep linear.
  EXPECT_GE(kept, 9) << tables;
}

TEST(AccelExtendedModels, TemperatureModelSaysWhatItNeeds) {
  const AccelModel t = truth(AccelModelKind::kLinear);
  {
    const auto rec = sim::simulate_protocol(protocol(t, 3, false));
    try {
      (void)calibrate_accel(rec.log, options(AccelModelKind::kTemperature));
      FAIL() << "no temperature column accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("temperature column"), std::string::npos) << e.what();
    }
  }
  auto o = protocol(t, 3, true);
  o.temp_start_c = o.temp_end_c = 25.0;  // a sensor already warm: the temperature is constant
  const auto rec = sim::simulate_protocol(o);
  try {
    (void)calibrate_accel(rec.log, options(AccelModelKind::kTemperature));
    FAIL() << "a constant temperature accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("span only 0.00 K"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("warms up"), std::string::npos) << e.what();
  }
}

TEST(AccelUncertainty, TwoSigmaCoverageOverFiftySimulations) {
  // The reported 1-sigma of every parameter, over 50 seeded recordings of each model: the
  // fraction of errors within 2 sigma must be that of a normal error, 0.954 (0.90-0.99).
  for (auto kind : {AccelModelKind::kLinear, AccelModelKind::kQuadratic,
                    AccelModelKind::kAsymmetric, AccelModelKind::kTemperature}) {
    int within = 0, total = 0;
    const AccelModel t = truth(kind);
    for (std::uint64_t seed = 100; seed < 150; ++seed) {
      auto o = protocol(t, seed, kind == AccelModelKind::kTemperature);
      o.poses = 24;
      const auto rec = sim::simulate_protocol(o);
      auto opt = options(kind);
      opt.threshold_factor = 8.0;  // the sweep's choice depends on the noise: keep it fixed
      const auto cal = calibrate_accel(rec.log, opt);
      const AccelModel::Params err =
          cal.fit.model.params() - at_reference_of(t, cal.fit.model).params();
      for (int k = 0; k < 9; ++k, ++total) within += std::abs(err[k]) < 2 * cal.fit.sigma[k];
      const Eigen::VectorXd ee = cal.fit.model.extra_params() - t.extra_params();
      for (Eigen::Index k = 0; k < ee.size(); ++k, ++total)
        within += std::abs(ee[k]) < 2 * cal.fit.extra_sigma[k];
    }
    const double fraction = static_cast<double>(within) / total;
    EXPECT_GE(fraction, 0.90) << models::to_string(kind) << ": " << within << " of " << total;
    EXPECT_LE(fraction, 0.99) << models::to_string(kind) << ": " << within << " of " << total;
    std::printf("[ coverage ] %s: %d of %d errors within 2 sigma (%.3f)\n",
                std::string(models::to_string(kind)).c_str(), within, total, fraction);
  }
}

}  // namespace
}  // namespace plumb::calib
