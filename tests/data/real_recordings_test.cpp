// The public recordings in ../shared/data: each test skips, saying so, when its folder is absent.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <sstream>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/eval/compare.hpp"
#include "plumb/formats/imu_tk.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "support/recordings.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

// imu_tk's own result on its XSens recording (values from shared/data/imu_tk/SOURCE.md):
// a = T·K·(raw − b), T upper triangular.
Eigen::Vector3d imu_tk_accel(const Eigen::Vector3d& raw) {
  Eigen::Matrix3d T;
  T << 1, -0.003359299033, -0.008906394743, 0, 1, -0.02133411939, 0, 0, 1;
  const Eigen::Vector3d k(0.002412784628, 0.002427122796, 0.002411680276);
  const Eigen::Vector3d b(33124.18256, 33275.17943, 32364.41565);
  return T * k.asDiagonal() * (raw - b);
}

TEST(RealRecordings, XsensAccelFinds38PosesAndBeatsImuTkOnThePoseMeans) {
  PLUMB_REQUIRE_DATA(acc, "imu_tk/xsens_acc.mat");
  PLUMB_REQUIRE_DATA(gyr, "imu_tk/xsens_gyro.mat");
  const io::ImuLog log = io::read_split_logs({acc, gyr, ""});
  calib::AccelCalibrationOptions o;
  o.output_units = AccelUnits::kMetersPerSecond2;
  o.gravity = 9.81744;
  const auto cal = calib::calibrate_accel(log, o);
  ASSERT_EQ(cal.poses.size(), 38u);
  EXPECT_EQ(cal.fit.model.input_units, AccelUnits::kCounts);
  double ss = 0;
  for (const auto& p : cal.poses) {
    const double r = imu_tk_accel(p.accel_mean_raw).norm() - 9.81744;
    ss += r * r;
  }
  const double imu_tk_rmse = std::sqrt(ss / static_cast<double>(cal.poses.size()));
  std::printf("XSens: 38 pose means: imu_tk RMSE %.6f m/s^2, plumb %.6f m/s^2 (before: %.6f, %s)\n",
              imu_tk_rmse, cal.fit.rmse_after, cal.fit.rmse_before,
              std::string(calib::to_string(cal.fit.before_model)).c_str());
  // imu_tk's published parameters (SOURCE.md) fit our 38 pose means to a small part of the raw
  // residual, as its own fit of its poses does: our poses are its poses.
  EXPECT_LT(imu_tk_rmse, 0.05 * cal.fit.rmse_before);
  EXPECT_LE(cal.fit.rmse_after, imu_tk_rmse);
  // Scales agree with the factory's 415, 413, 415 counts per m/s^2 within 0.5 %.
  const Eigen::Vector3d factory(415, 413, 415);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(1.0 / cal.fit.model.scale[k], factory[k], 0.005 * factory[k]) << "axis " << k;
}

// The model choice on the XSens poses. The held-out RMSE of the chosen model next
// to every candidate's and imu_tk's parameters' (fitted by imu_tk on all poses, so theirs is
// an in-sample figure: a held-out one would be higher).
TEST(RealRecordings, XsensModelChoiceKeepsSeed9OnHeldOutPoses) {
  PLUMB_REQUIRE_DATA(acc, "imu_tk/xsens_acc.mat");
  PLUMB_REQUIRE_DATA(gyr, "imu_tk/xsens_gyro.mat");
  const io::ImuLog log = io::read_split_logs({acc, gyr, ""});
  calib::AccelCalibrationOptions o;
  o.output_units = AccelUnits::kMetersPerSecond2;
  o.gravity = 9.81744;
  o.choose_model = true;
  const auto cal = calib::calibrate_accel(log, o);
  ASSERT_TRUE(cal.model_choice);
  std::printf("%s", report::accel_model_choice_table(*cal.model_choice, "m/s^2").c_str());
  double ss = 0;
  for (const auto& p : cal.poses) {
    const double r = imu_tk_accel(p.accel_mean_raw).norm() - 9.81744;
    ss += r * r;
  }
  std::printf("XSens: imu_tk's parameters on the same 38 poses (in-sample) %.6f m/s^2\n",
              std::sqrt(ss / 38.0));
  EXPECT_EQ(cal.fit.model.kind, models::AccelModelKind::kLinear);
  // A held-out residual is the in-sample one over 1 − h (the pose's leverage, p/N = 9/38 on
  // average): above the in-sample RMSE, and not past 1/(1 − 9/38) of it by more than the
  // leverages' spread (a quarter).
  EXPECT_GT(cal.fit.rmse_held_out, cal.fit.rmse_after);
  EXPECT_LT(cal.fit.rmse_held_out, 1.25 * cal.fit.rmse_after / (1.0 - 9.0 / 38.0));
  // The extended models fit the 38 poses better and predict them worse.
  for (std::size_t i = 1; i < cal.model_choice->trials.size(); ++i) {
    const auto& t = cal.model_choice->trials[i];
    if (!t.fit) continue;
    EXPECT_LT(t.fit->rmse_after, cal.fit.rmse_after) << models::to_string(t.kind);
    EXPECT_GT(t.cv.rmse, cal.fit.rmse_held_out) << models::to_string(t.kind);
  }
}

// imu_tk's gyroscope result on the same recording: w = T_g·K_g·(raw − b_g).
models::GyroModel imu_tk_gyro() {
  models::GyroModel g;
  Eigen::Matrix3d T;
  T << 1, 0.005936340457, 0.001111009494, 0.008088118406, 1, -0.05355686184, 0.02530672142,
      -0.002551302866, 1;
  const Eigen::Vector3d k(0.0002092945259, 0.0002098985397, 0.0002094829842);
  g.matrix = T * k.asDiagonal();
  g.bias << 32777.13994, 32459.80288, 32511.84746;
  g.input_units = GyroUnits::kCounts;
  return g;
}

TEST(RealRecordings, XsensGyroPredictsGravityAtLeastAsWellAsImuTk) {
  PLUMB_REQUIRE_DATA(acc, "imu_tk/xsens_acc.mat");
  PLUMB_REQUIRE_DATA(gyr, "imu_tk/xsens_gyro.mat");
  const io::ImuLog log = io::read_split_logs({acc, gyr, ""});
  calib::AccelCalibrationOptions o;
  o.output_units = AccelUnits::kMetersPerSecond2;
  o.gravity = 9.81744;
  const auto accel = calib::calibrate_accel(log, o);
  calib::GyroCalibrationOptions plain;  // the matrix model, bias from the still start (imu_tk)
  plain.choose_model = false;
  const auto gyro = calib::calibrate_gyro(log, accel, plain);
  ASSERT_EQ(gyro.motions.size(), 37u);
  // Both evaluated the same way: each tool's own accelerometer gives the gravity directions
  // (imu_tk's frame differs from ours), each tool's gyroscope carries them across the same 37
  // motions.
  const auto e_imu_tk =
      calib::gravity_prediction_errors_deg(log, accel.poses, imu_tk_accel, imu_tk_gyro());
  double ss = 0;
  for (double e : e_imu_tk) ss += e * e;
  const double imu_tk_rms = std::sqrt(ss / static_cast<double>(e_imu_tk.size()));
  std::printf("XSens gyro: 37 motions: imu_tk RMS %.4f deg, plumb %.4f deg (before %.4f, %s)\n",
              imu_tk_rms, gyro.rms_after_deg, gyro.rms_before_deg,
              std::string(to_string(gyro.before_model)).c_str());
  EXPECT_EQ(gyro.motions_used, 37u);
  // plumb's plain model (bias = still-start mean, as imu_tk) lands within 1 % of imu_tk: 0.530
  // vs 0.528 deg; the difference comes from the accelerometer frames the gravity directions
  // are taken in. With the bias refined (--gyro-bias fit) plumb is well below it (next check).
  EXPECT_LE(gyro.rms_after_deg, 1.01 * imu_tk_rms);
  calib::GyroCalibrationOptions fit_bias = plain;
  fit_bias.fit_bias = true;
  const auto gyro_fb = calib::calibrate_gyro(log, accel, fit_bias);
  std::printf("XSens gyro, bias refined: plumb %.4f deg\n", gyro_fb.rms_after_deg);
  EXPECT_LT(gyro_fb.rms_after_deg, imu_tk_rms);
  // Why both sit near 0.53 deg: this gyro is g-sensitive. Its still-pose means move with
  // gravity by 1.2e-3 rad/s RMS (0.07 deg/s), the plain run says so, and G fitted on the still
  // poses alone (it never sees the motions) cuts the motions' residual to a quarter.
  bool warned = false;
  for (const auto& w : messages(gyro.diagnostics, Severity::kWarning))
    warned |= w.find("g-sensitive") != std::string::npos;
  EXPECT_TRUE(warned);
  calib::GyroCalibrationOptions gs = plain;
  gs.g_sensitive = true;
  const auto gyro_gs = calib::calibrate_gyro(log, accel, gs);
  std::printf("XSens gyro, g-sensitive: plumb %.4f deg; G max %.3g rad/s per m/s^2\n",
              gyro_gs.rms_after_deg, gyro_gs.model.g_sensitivity.cwiseAbs().maxCoeff());
  EXPECT_LT(gyro_gs.rms_after_deg, 0.3 * imu_tk_rms);
  // The pose means are explained to within their scatter: F far beyond chance.
  ASSERT_TRUE(gyro_gs.pose_rates.has_value());
  EXPECT_GT(gyro_gs.pose_rates->f_statistic, 50.0);
  // Scales within 0.5 % of the XSens factory values, 4778, 4758, 4766 counts per rad/s.
  const Eigen::Vector3d factory(4778, 4758, 4766);
  const auto d = gyro.model.decompose();
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(1.0 / d.scale[k], factory[k], 0.005 * factory[k]) << "axis " << k;
  // The default chooses by held-out motions: a g-sensitive model, at least 20 % below imu_tk
  // (the user who does not know the flag gets the better answer).
  const auto chosen = calib::calibrate_gyro(log, accel, {});
  ASSERT_TRUE(chosen.model_choice);
  std::printf("%s", report::gyro_model_choice_table(*chosen.model_choice).c_str());
  EXPECT_TRUE(chosen.model.g_sensitive());
  EXPECT_LE(chosen.rms_after_deg, 0.8 * imu_tk_rms);
  // Held out, too: the chosen model predicts motions it was not fitted to at least 20 % better.
  const auto& best = chosen.model_choice->trials[chosen.model_choice->chosen];
  EXPECT_LE(best.rms_held_out_deg, 0.8 * imu_tk_rms);
}

TEST(RealRecordings, XsensImuTkCalibFilesLoadAndCompare) {
  PLUMB_REQUIRE_DATA(acc, "imu_tk/xsens_acc.mat");
  PLUMB_REQUIRE_DATA(gyr, "imu_tk/xsens_gyro.mat");
  const io::ImuLog log = io::read_split_logs({acc, gyr, ""});
  // imu_tk's .calib files, written from the values in SOURCE.md.
  formats::ImuTkTriad ta, tg;
  ta.misalignment << 1, -0.003359299033, -0.008906394743, 0, 1, -0.02133411939, 0, 0, 1;
  ta.scale = Eigen::Vector3d(0.002412784628, 0.002427122796, 0.002411680276).asDiagonal();
  ta.bias << 33124.18256, 33275.17943, 32364.41565;
  tg = formats::parse_imu_tk_calib(
      formats::to_imu_tk_calib(formats::gyro_to_imu_tk({imu_tk_gyro(), {}, {}})), "g");
  const auto ta2 = formats::parse_imu_tk_calib(formats::to_imu_tk_calib(ta), "a");
  const auto theirs =
      formats::from_imu_tk(ta2, &tg, AccelUnits::kCounts, AccelUnits::kMetersPerSecond2,
                           GyroUnits::kCounts, GyroUnits::kRadPerSecond);
  calib::AccelCalibrationOptions o;
  o.output_units = AccelUnits::kMetersPerSecond2;
  o.gravity = 9.81744;
  const auto accel = calib::calibrate_accel(log, o);
  models::ImuCalibration ours;
  ours.accelerometer = models::AccelBlock{
      accel.fit.model, std::nullopt,
      models::AccelFitInfo{38, 0, 0, "", 9.81744, 0, AccelUnits::kMetersPerSecond2}};
  calib::GyroCalibrationOptions plain;  // imu_tk's model, to compare like with like
  plain.choose_model = false;
  ours.gyroscope =
      models::GyroBlock{calib::calibrate_gyro(log, accel, plain).model, std::nullopt, std::nullopt};
  const auto c = eval::compare_calibrations(ours, theirs, log);
  std::printf(
      "compare on XSens: %zu poses: accel RMSE plumb %.6f imu_tk %.6f m/s^2; gyro %.4f vs %.4f "
      "deg\n",
      c.poses, c.a.accel_rmse, c.b.accel_rmse, *c.a.gyro_rms_deg, *c.b.gyro_rms_deg);
  EXPECT_EQ(c.poses, 38u);
  // imu_tk's published parameters fit the poses to a small part of their raw residual.
  EXPECT_LT(c.b.accel_rmse, 0.05 * accel.fit.rmse_before);
  EXPECT_LT(c.a.accel_rmse, c.b.accel_rmse);
  EXPECT_NEAR(*c.a.gyro_rms_deg, *c.b.gyro_rms_deg, 0.02 * *c.b.gyro_rms_deg);
}

// The MPU-6050's hand-held poses cannot pin its accelerometer (see the next test), so its
// gyroscope is calibrated against the authors' accelerometer result (reference_params_acc.csv,
// a = T·K·(raw + b) with T = [1 −a_yz a_zy; 0 1 −a_zx; 0 0 1]), as `plumb calibrate
// --accel-from` does; then applied to the separate 90° rotation recording, it must carry the
// gravity direction before the rotation onto the one after within 0.5°.
TEST(RealRecordings, Mpu6050GyroIntegratesTheNinetyDegreeTestWithinHalfADegree) {
  PLUMB_REQUIRE_DATA(cal_path, "mpu6050_tedaldi_tomisuarez/example_data_calibration.csv");
  PLUMB_REQUIRE_DATA(rot_path, "mpu6050_tedaldi_tomisuarez/imu_90_x_rot.csv");
  PLUMB_REQUIRE_DATA(ref_path, "mpu6050_tedaldi_tomisuarez/reference_params_acc.csv");
  const std::string ref_text = test::slurp(ref_path);
  std::vector<double> v;
  std::istringstream in(ref_text);
  for (double x; in >> x;) v.push_back(x);
  ASSERT_EQ(v.size(), 9u);
  formats::ImuTkTriad t;
  t.misalignment << 1, -v[0], v[1], 0, 1, -v[2], 0, 0, 1;
  t.scale = Eigen::Vector3d(v[3], v[4], v[5]).asDiagonal();
  t.bias << -v[6], -v[7], -v[8];
  const auto given =
      formats::from_imu_tk(t, nullptr, AccelUnits::kCounts, AccelUnits::kMetersPerSecond2,
                           GyroUnits::kCounts, GyroUnits::kDegPerSecond);
  const io::ImuLog log = io::read_log(cal_path);
  const auto accel = calib::accel_with_known_model(log, given.accelerometer->model, {}, 100.0);
  calib::GyroCalibrationOptions go;
  go.output_units = GyroUnits::kDegPerSecond;
  go.choose_model = false;  // the matrix model: its bias is swapped for the other log's below
  const auto gyro = calib::calibrate_gyro(log, accel, go);
  std::printf("MPU-6050 gyro: %zu motions, %.3f -> %.3f deg; scales %.2f %.2f %.2f LSB/(deg/s)\n",
              gyro.motions_used, gyro.rms_before_deg, gyro.rms_after_deg,
              1 / gyro.model.decompose().scale[0], 1 / gyro.model.decompose().scale[1],
              1 / gyro.model.decompose().scale[2]);

  const io::ImuLog rot = io::read_log(rot_path);
  detect::StaticDetector det(rot, {});
  const auto start = det.still_start();
  const auto still = det.intervals(start, 20.0);
  ASSERT_GE(still.size(), 2u);
  const auto& before = still.front();
  const auto& after = still.back();
  auto mean = [&](std::size_t a, std::size_t e) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t i = a; i < e; ++i) m += rot.accel_raw[i];
    return given.accelerometer->model.apply(m / static_cast<double>(e - a), kNoTemperature)
        .normalized();
  };
  const Eigen::Vector3d g0 = mean(before.end - 100, before.end);
  const Eigen::Vector3d g1 = mean(after.begin, after.begin + 100);
  // The gyro's turn-on bias differs from one power-up to the next, so the bias is taken, as
  // firmware does at start-up, from this recording's still start; scale and axes come from
  // the calibration.
  models::GyroModel applied = gyro.model;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = start.range.begin; i < start.range.end; ++i) b += rot.gyro_raw[i];
  applied.bias = b / static_cast<double>(start.range.size());
  std::printf(
      "MPU-6050 gyro bias: calibration log (%.1f, %.1f, %.1f), 90 deg log (%.1f, %.1f, %.1f) "
      "counts\n",
      gyro.model.bias[0], gyro.model.bias[1], gyro.model.bias[2], applied.bias[0], applied.bias[1],
      applied.bias[2]);
  const Eigen::Quaterniond q = calib::integrate_rotation(rot, before.end - 1, after.begin, applied);
  const Eigen::Vector3d predicted = q.conjugate() * g0;
  const double tilt = std::acos(std::clamp(g0.dot(g1), -1.0, 1.0)) * kDegPerRad;
  const double err = std::acos(std::clamp(predicted.dot(g1), -1.0, 1.0)) * kDegPerRad;
  std::printf(
      "MPU-6050 90 deg test: accelerometer tilt %.2f deg, gyro-predicted gravity off by %.3f deg "
      "(rotation %.2f deg)\n",
      tilt, err, 2 * std::acos(std::min(1.0, std::abs(q.w()))) * kDegPerRad);
  EXPECT_NEAR(tilt, 90.0, 5.0);
  EXPECT_LT(err, 0.5);
}

TEST(RealRecordings, Mpu6050HandHeldPosesAreRefusedWithAReason) {
  // ~9 hand-held poses meant to be held 3 s: the authors' own static intervals
  // (reference_static_intervals.csv) keep 0.02-4.3 s of each, most under 2 s. Too few still
  // poses for 9 parameters: refused, saying how many were found and how to record instead.
  PLUMB_REQUIRE_DATA(path, "mpu6050_tedaldi_tomisuarez/example_data_calibration.csv");
  const io::ImuLog log = io::read_log(path);
  calib::AccelCalibrationOptions poses;
  poses.data = calib::AccelData::kPoses;
  try {
    const auto cal = calib::calibrate_accel(log, poses);
    FAIL() << "calibrated from " << cal.poses.size() << " hand-held poses";
  } catch (const DataError& e) {
    std::printf("MPU-6050: refused: %s\n", e.what());
    const std::string what = e.what();
    EXPECT_NE(what.find("static poses found; need at least 9"), std::string::npos) << what;
    EXPECT_NE(what.find("hold each pose still for 2 s"), std::string::npos) << what;
  }
  // The default (auto) takes the hand motion's quasi-static samples instead, saying why, and
  // does better than the raw readings over them.
  const auto cal = calib::calibrate_accel(log, {});
  EXPECT_EQ(cal.data, calib::AccelData::kTumble);
  const std::string why = calib::describe(cal.data_choice, "g");
  EXPECT_EQ(cal.data_choice.reason, calib::AccelDataReason::kNoUsablePoses) << why;
  EXPECT_NE(why.find("static poses found"), std::string::npos) << why;
  std::printf("MPU-6050, auto: tumble, RMSE %.4f -> %.4f g over %zu windows\n",
              cal.quasi_static_summary.rmse_before, cal.quasi_static_summary.rmse_after,
              cal.quasi_static_summary.quasi_static);
  EXPECT_LT(cal.quasi_static_summary.rmse_after, 0.5 * cal.quasi_static_summary.rmse_before);
}

TEST(RealRecordings, FerrarisSixOrientationsAreTooFewDistinctOnes) {
  PLUMB_REQUIRE_DATA(path, "imucal_ferraris/example_ferraris_session.csv");
  io::ReadOptions ro;
  ro.rate_hz = 102.4;
  const io::ImuLog log = io::read_log(path, ro);
  try {
    (void)calib::calibrate_accel(log, {});
    FAIL() << "six orientations cannot determine nine parameters";
  } catch (const DataError& e) {
    std::printf("Ferraris: refused: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("distinct orientations"), std::string::npos) << e.what();
  }
}

TEST(RealRecordings, CkExplorerManyPoseLog) {
  // A logger that kept only still segments (no still start, no motion): --min-still-start 1.
  PLUMB_REQUIRE_DATA(path, "ck_explorer_acc_mag/acc_log.csv");
  const io::ImuLog log = io::read_log(path, test::ck_explorer_read_options());
  const auto cal = calib::calibrate_accel(log, test::ck_explorer_accel_options());
  std::printf("ck_explorer: %zu poses, RMSE %.6f -> %.6f g\n", cal.poses.size(),
              cal.fit.rmse_before, cal.fit.rmse_after);
  EXPECT_GT(cal.poses.size(), 60u);
  EXPECT_LT(cal.fit.rmse_after, 0.5 * cal.fit.rmse_before);
}

// The same log with every detector default: no 5 s still start, so the quietest windows set
// the still level (no flag needed any more), and most of the poses are found.
TEST(RealRecordings, CkExplorerManyPoseLogWithTheDefaults) {
  PLUMB_REQUIRE_DATA(path, "ck_explorer_acc_mag/acc_log.csv");
  const io::ImuLog log = io::read_log(path, test::ck_explorer_read_options());
  const auto cal = calib::calibrate_accel(log, {});
  std::printf("ck_explorer, defaults: %s; %zu poses, RMSE %.6f -> %.6f g, held out %.6f g\n",
              cal.still_start.description.c_str(), cal.poses.size(), cal.fit.rmse_before,
              cal.fit.rmse_after, cal.fit.rmse_held_out);
  EXPECT_EQ(cal.still_start.rule, detect::StillRule::kQuietestWindows);
  EXPECT_GT(cal.poses.size(), 60u);
  EXPECT_LT(cal.fit.rmse_held_out, 0.15 * cal.fit.rmse_before);
}

TEST(RealRecordings, CkExplorerModelChoiceTable) {
  // 89 poses: the quadratic model predicts the held-out poses better than linear; whether it
  // is chosen follows the rule (both the gain in standard errors and the fraction) applied to
  // the table itself.
  PLUMB_REQUIRE_DATA(path, "ck_explorer_acc_mag/acc_log.csv");
  const io::ImuLog log = io::read_log(path, test::ck_explorer_read_options());
  auto o = test::ck_explorer_accel_options();
  o.choose_model = true;
  const auto cal = calib::calibrate_accel(log, o);
  ASSERT_TRUE(cal.model_choice);
  std::printf("%s", report::accel_model_choice_table(*cal.model_choice, "g").c_str());
  const auto& trials = cal.model_choice->trials;
  ASSERT_GE(trials.size(), 3u);
  EXPECT_GT(trials[0].cv.rmse, trials[0].fit->rmse_after);
  ASSERT_TRUE(trials[1].fit);
  EXPECT_LT(trials[1].cv.rmse, 0.8 * trials[0].cv.rmse);
  const calib::AccelModelChoiceOptions rule;
  std::size_t best = 0;
  for (std::size_t i = 1; i < trials.size(); ++i)
    if (trials[i].fit && trials[i].t_vs_linear > rule.min_t &&
        trials[i].cv.rmse < (1 - rule.min_gain) * trials[0].cv.rmse &&
        (best == 0 || trials[i].cv.rmse < trials[best].cv.rmse))
      best = i;
  EXPECT_EQ(cal.fit.model.kind, trials[best].kind);
}

}  // namespace
}  // namespace plumb
