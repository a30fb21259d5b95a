// The gyroscope model choice by held-out motions (docs/gyro_model_choice.md).

#include <gtest/gtest.h>

#include <cmath>

#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "support/protocol_options.hpp"

namespace plumb::calib {
namespace {

// A MEMS-like g-sensitivity (up to 2.7e-4 rad/s per m/s², as imu_tk's XSens shows).
Eigen::Matrix3d truth_g_sensitivity() {
  Eigen::Matrix3d G;
  G << 1.6e-5, 6.1e-5, 1.36e-4, -2.65e-4, 1.7e-5, 1.74e-4, -1.40e-4, -1.67e-4, 4.9e-5;
  return G;
}

// 30 poses at 200 Hz, gyro white noise 0.005 deg/s/sqrt(Hz), accelerometer 100 ug/sqrt(Hz).
sim::ProtocolOptions noisy_protocol(const Eigen::Matrix3d& G, double rate = 200, int poses = 30) {
  auto o = test::physical_protocol(rate, poses);
  o.accel_noise_density = 100e-6;
  o.gyro_noise_density = 0.005 / kDegPerRad;
  o.gyro.g_sensitivity = G;
  return o;
}

const GyroModelTrial& chosen_trial(const GyroCalibration& g) {
  return g.model_choice->trials[g.model_choice->chosen];
}

TEST(GyroModelChoice, AutoChoosesGSensitiveAndRecoversG) {
  const auto rec = sim::simulate_protocol(noisy_protocol(truth_g_sensitivity()));
  const auto accel = calibrate_accel(rec.log, {});
  const auto g = calibrate_gyro(rec.log, accel, {});
  ASSERT_TRUE(g.model_choice);
  const auto& c = *g.model_choice;
  ASSERT_EQ(c.trials.size(), 4u) << report::gyro_model_choice_table(c);
  EXPECT_TRUE(chosen_trial(g).g_sensitive) << report::gyro_model_choice_table(c);
  EXPECT_TRUE(g.model.g_sensitive());
  // The chosen calibration is the one its trial describes.
  EXPECT_EQ(chosen_trial(g).model->g_sensitivity, g.model.g_sensitivity);
  // G as the fixed g-sensitive model recovers it: each pose mean carries 5e-5 rad/s of white
  // noise, 30 poses over +-9.8 m/s^2 pin each element to about 1.6e-6 (1-sigma).
  const Eigen::Matrix3d err = g.model.g_sensitivity - truth_g_sensitivity();
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 1e-5) << g.model.g_sensitivity;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(err(r, k)), 4 * g.g_sensitivity_sigma(r, k));
  // The plain model's held-out error is the G*a it cannot take out: several times the chosen.
  EXPECT_GT(c.trials.front().rms_held_out_deg, 2 * chosen_trial(g).rms_held_out_deg)
      << report::gyro_model_choice_table(c);
  EXPECT_NE(report::gyro_model_choice_table(c).find("<- chosen"), std::string::npos);
  // The file names the chosen model and reads back as it.
  models::ImuCalibration file;
  file.gyroscope = gyro_block(g);
  const std::string text = io::to_yaml(file);
  EXPECT_NE(text.find("model: g-sensitive"), std::string::npos) << text;
  const auto back = io::parse_calibration(text, "chosen.yaml");
  ASSERT_TRUE(back.gyroscope);
  EXPECT_LT((back.gyroscope->model.g_sensitivity - g.model.g_sensitivity).cwiseAbs().maxCoeff(),
            1e-12);
}

TEST(GyroModelChoice, NoGSensitivityKeepsTheMatrixModel) {
  const auto rec = sim::simulate_protocol(noisy_protocol(Eigen::Matrix3d::Zero()));
  const auto accel = calibrate_accel(rec.log, {});
  const auto g = calibrate_gyro(rec.log, accel, {});
  ASSERT_TRUE(g.model_choice);
  // No G and a constant bias the still start measures: nothing richer predicts better.
  EXPECT_EQ(g.model_choice->chosen, 0u) << report::gyro_model_choice_table(*g.model_choice);
  EXPECT_FALSE(g.model.g_sensitive());
  EXPECT_FALSE(g.bias_fitted);
}

TEST(GyroModelChoice, OnlyWhatIsLeftFreeIsChosen) {
  const auto rec = sim::simulate_protocol(noisy_protocol(truth_g_sensitivity(), 100, 16));
  const auto accel = calibrate_accel(rec.log, {});
  GyroCalibrationOptions fit_bias;  // the bias fixed to "fit": plain and g-sensitive compared
  fit_bias.choice.vary_bias = false;
  fit_bias.fit_bias = true;
  const auto g = calibrate_gyro(rec.log, accel, fit_bias);
  ASSERT_TRUE(g.model_choice);
  ASSERT_EQ(g.model_choice->trials.size(), 2u);
  for (const auto& t : g.model_choice->trials) EXPECT_TRUE(t.fit_bias);
  EXPECT_TRUE(g.bias_fitted);
  // Nothing left free: no choice, the model as named.
  GyroCalibrationOptions fixed;
  fixed.choice.vary_bias = fixed.choice.vary_g_sensitivity = false;
  const auto f = calibrate_gyro(rec.log, accel, fixed);
  EXPECT_FALSE(f.model_choice);
  EXPECT_FALSE(f.model.g_sensitive());
}

// The one Gauss–Newton step from the full fit against exact refits without each motion. The
// step's error is of second order in the parameter change a motion's removal causes (about
// 1/N of the parameters' noise); it must stay well below what the rule resolves: the
// candidates' held-out errors differ by min_gain = 5 % at least, so per motion the two must
// agree to 1 % of the exact error (plus 1e-4 deg for the integration's floor), and the choice
// must be the same.
TEST(GyroModelChoice, OneStepHeldOutAgreesWithExactRefits) {
  const auto rec = sim::simulate_protocol(noisy_protocol(truth_g_sensitivity(), 50, 14));
  const auto accel = calibrate_accel(rec.log, {});
  GyroCalibrationOptions exact;
  exact.choice.exact_refits = true;
  const auto a = calibrate_gyro(rec.log, accel, {});
  const auto e = calibrate_gyro(rec.log, accel, exact);
  ASSERT_TRUE(a.model_choice && e.model_choice);
  ASSERT_EQ(a.model_choice->trials.size(), e.model_choice->trials.size());
  EXPECT_EQ(a.model_choice->chosen, e.model_choice->chosen);
  std::size_t compared = 0;
  double worst = 0;
  for (std::size_t i = 0; i < a.model_choice->trials.size(); ++i) {
    const auto& ta = a.model_choice->trials[i];
    const auto& te = e.model_choice->trials[i];
    ASSERT_EQ(ta.held_out_deg.size(), te.held_out_deg.size());
    for (std::size_t j = 0; j < ta.held_out_deg.size(); ++j) {
      if (!std::isfinite(te.held_out_deg[j])) continue;
      const double d = std::abs(ta.held_out_deg[j] - te.held_out_deg[j]);
      worst = std::max(worst, d / te.held_out_deg[j]);
      EXPECT_LT(d, 0.01 * te.held_out_deg[j] + 1e-4) << ta.name() << " motion " << j;
      ++compared;
    }
    EXPECT_NEAR(ta.rms_held_out_deg, te.rms_held_out_deg, 0.005 * te.rms_held_out_deg);
    // Held out is worse than fitted: the motion's own fit no longer bends towards it.
    EXPECT_GT(te.rms_held_out_deg, te.rms_fit_deg);
  }
  EXPECT_EQ(compared, 4 * 13u);
  std::printf("one-step vs exact held-out: worst relative difference %.2g over %zu\n", worst,
              compared);
}

}  // namespace
}  // namespace plumb::calib
