// plan_accel against the fitter it predicts: seeded simulations of the planned protocol, fitted
// by calibrate_accel, must scatter as the plan says; and the plan's scaling and refusals.

#include "plumb/plan/plan.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "support/protocol_options.hpp"

namespace plumb::plan {
namespace {

AccelPlanOptions plan_for(const sim::ProtocolOptions& p) {
  AccelPlanOptions o;
  o.poses = p.poses;
  o.hold_s = p.hold_s;
  o.still_start_s = p.still_start_s;
  o.rate_hz = p.rate_hz;
  o.accel_noise_density = p.accel_noise_density;
  o.gravity = p.gravity;
  o.directions = sim::spread_directions(p.poses, p.seed);  // the simulator's poses
  return o;
}

// 40 seeded recordings: the RMS of each parameter's error (the truth is known, so the RMS is
// the standard deviation about zero) against the RMS of the planned sigma over the same
// seeds (each seed spins the pose set). The RMS of 40 normal draws has a relative error of
// about 1/sqrt(80) = 11 %, so 35 % is a 3-sigma bound.
TEST(PlanAccel, PredictedSigmaMatchesTheScatterOfSimulatedFits) {
  constexpr int kRuns = 40;
  const double density = 150e-6;  // g/sqrt(Hz)
  Eigen::Matrix<double, 9, 1> err2 = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 1> pred2 = Eigen::Matrix<double, 9, 1>::Zero();
  for (int run = 0; run < kRuns; ++run) {
    auto p = test::physical_protocol(100, 24, 1000 + static_cast<std::uint64_t>(run));
    p.accel_noise_density = density;
    p.with_gyro = true;
    const AccelPlan plan = plan_accel(plan_for(p));
    const auto rec = sim::simulate_protocol(p);
    calib::AccelCalibrationOptions co;
    co.input_units = AccelUnits::kG;
    co.output_units = AccelUnits::kG;
    const auto cal = calib::calibrate_accel(rec.log, co);
    ASSERT_EQ(cal.poses.size(), 24u) << "run " << run;
    const auto err = (cal.fit.model.params() - p.accel.params()).eval();
    err2 += err.cwiseAbs2();
    pred2 += plan.sigma.cwiseAbs2();
  }
  const auto& names = accel_param_names();
  for (int k = 0; k < 9; ++k) {
    const double empirical = std::sqrt(err2[k] / kRuns), predicted = std::sqrt(pred2[k] / kRuns);
    std::printf("%-5s predicted %.3e  empirical %.3e  ratio %.3f\n", names[k].c_str(), predicted,
                empirical, empirical / predicted);
    EXPECT_NEAR(empirical / predicted, 1.0, 0.35) << names[k];
  }
}

TEST(PlanAccel, SigmaScalesAsOneOverRootHoldAndWithTheNoiseDensity) {
  AccelPlanOptions o;
  o.poses = 24;
  o.hold_s = 3;  // the detector keeps 1.8 s (1 s window, 0.1 s trims)
  o.rate_hz = 200;
  o.accel_noise_density = 100e-6;
  const AccelPlan base = plan_accel(o);
  ASSERT_GT(base.sigma.minCoeff(), 0);
  o.hold_s = 1.2 + 4 * 1.8;
  const AccelPlan longer = plan_accel(o);
  EXPECT_LT((longer.sigma - base.sigma / 2).cwiseAbs().maxCoeff(), 1e-12 * base.sigma.maxCoeff());
  o.hold_s = 3;
  o.accel_noise_density = 300e-6;
  const AccelPlan noisier = plan_accel(o);
  EXPECT_LT((noisier.sigma - base.sigma * 3).cwiseAbs().maxCoeff(), 1e-12 * base.sigma.maxCoeff());
  // The rate at a fixed hold and density does not matter: more samples, each noisier.
  o.accel_noise_density = 100e-6;
  o.rate_hz = 50;
  EXPECT_LT((plan_accel(o).sigma - base.sigma).cwiseAbs().maxCoeff(),
            1e-12 * base.sigma.maxCoeff());
}

TEST(PlanAccel, DefaultCubeSetIsWellConditionedAndPoseNoiseIsDensityOverRootHold) {
  AccelPlanOptions o;
  o.poses = 26;
  o.hold_s = 5.2;  // 4 s kept
  o.accel_noise_density = 150e-6;
  const AccelPlan plan = plan_accel(o);
  EXPECT_DOUBLE_EQ(plan.kept_s, 4.0);
  EXPECT_EQ(plan.distinct_orientations, 26u);
  EXPECT_TRUE(plan.weak_parameters.empty());
  EXPECT_TRUE(plan.missing_orientations.empty());
  EXPECT_LT(plan.condition_number, 20);
  EXPECT_NEAR(plan.sigma_pose, 150e-6 / 2, 1e-15);
  // A bias is seen by the poses along its axis: sigma between sigma_pose/sqrt(N) and sigma_pose.
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(plan.sigma[k], plan.sigma_pose / std::sqrt(26.0));
    EXPECT_LT(plan.sigma[k], plan.sigma_pose);
  }
}

TEST(PlanAccel, AHoldTheDetectorWouldDropIsRefused) {
  AccelPlanOptions o;
  o.hold_s = 2;  // 0.8 s kept, below the detector's 1 s
  o.accel_noise_density = 150e-6;
  try {
    (void)plan_accel(o);
    FAIL() << "a 2 s hold accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("hold each pose 2.2 s or longer"), std::string::npos)
        << e.what();
  }
}

TEST(PlanAccel, FewerThanNinePosesAreNotDeterminable) {
  AccelPlanOptions o;
  o.poses = 8;
  o.accel_noise_density = 150e-6;
  try {
    (void)plan_accel(o);
    FAIL() << "8 poses accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("plan 9 or more"), std::string::npos) << e.what();
  }
}

TEST(PlanAccel, PosesInOnePlaneNameTheMissingOrientations) {
  AccelPlanOptions o;
  o.poses = 24;
  o.accel_noise_density = 150e-6;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * 3.14159265358979 * i / 12;
    o.directions.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  try {
    (void)plan_accel(o);
    FAIL() << "a planar pose set accepted";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("z near +g"), std::string::npos) << what;
    EXPECT_NE(what.find("z near -g"), std::string::npos) << what;
    EXPECT_NE(what.find("b_z"), std::string::npos) << what;
  }
}

TEST(PlanAccel, RepeatedOrientationsAreNotDistinct) {
  AccelPlanOptions o;
  o.poses = 24;
  o.accel_noise_density = 150e-6;
  o.directions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  try {
    (void)plan_accel(o);
    FAIL() << "6 orientations repeated 4 times accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("only 6 distinct orientations"), std::string::npos)
        << e.what();
  }
}

// ---- The gyroscope part ----

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  return a > 0 ? Eigen::AngleAxisd(a, phi / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

// The residual of a motion at piecewise-constant rates, integrated exactly: still (raw rate 0)
// for `before`, then the raw rate rotation/move for `move`, then still for `after`, each
// calibrated as M·(raw − b).
Eigen::Vector3d motion_residual(const Eigen::Matrix<double, 12, 1>& x,
                                const Eigen::Vector3d& g_from, const Eigen::Vector3d& g_to,
                                const Eigen::Vector3d& rotation, double move, double before,
                                double after) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = x[3 * r + c];
  const Eigen::Vector3d b = x.tail<3>();
  const Eigen::Matrix3d R = exp_so3(before * M * (-b)) * exp_so3(move * M * (rotation / move - b)) *
                            exp_so3(after * M * (-b));
  return g_to - R.transpose() * g_from;
}

TEST(PlanGyro, MotionJacobianMatchesCentralDifferences) {
  const Eigen::Vector3d g_from = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (const Eigen::Vector3d& rot :
       {Eigen::Vector3d(0.9, -1.4, 0.6), Eigen::Vector3d(0, 0, 3.1), Eigen::Vector3d(1e-3, 0, 0)}) {
    const double move = 2.0, before = 0.6, after = 0.6;
    const Eigen::Vector3d g_to = exp_so3(rot).transpose() * g_from;
    const auto J = gyro_motion_jacobian(g_from, rot, move, before, after);
    Eigen::Matrix<double, 12, 1> x0 = Eigen::Matrix<double, 12, 1>::Zero();
    x0[0] = x0[4] = x0[8] = 1.0;
    ASSERT_LT(motion_residual(x0, g_from, g_to, rot, move, before, after).norm(), 1e-12);
    for (int k = 0; k < 12; ++k) {
      const double h = 1e-6;
      Eigen::Matrix<double, 12, 1> xp = x0, xm = x0;
      xp[k] += h;
      xm[k] -= h;
      const Eigen::Vector3d fd = (motion_residual(xp, g_from, g_to, rot, move, before, after) -
                                  motion_residual(xm, g_from, g_to, rot, move, before, after)) /
                                 (2 * h);
      ASSERT_LT((J.col(k) - fd).norm(), 1e-7 * std::max(1.0, fd.norm()))
          << "parameter " << k << " rotation " << rot.transpose();
    }
  }
}

// The same derivative against calibrate_gyro's own integration (RK4 on a cubic through the
// samples) of a sampled motion, at a constant rate and minimum-jerk: the plan's residual is
// the fit's. A constant rate's corners are smoothed by the cubic over a sample either side,
// so 1 kHz and 1e-3.
TEST(PlanGyro, MotionJacobianMatchesTheCalibratorsIntegration) {
  const Eigen::Vector3d rot(0.7, -1.1, 0.5);
  const double move = 2.0, before = 0.6, after = 0.6, rate = 1000;
  for (const MoveProfile profile : {MoveProfile::kConstantRate, MoveProfile::kMinimumJerk}) {
    io::ImuLog log;
    log.rate_hz = rate;
    const auto n = static_cast<std::size_t>((before + move + after) * rate) + 1;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / rate, tau = (t - before) / move;
      double speed = 0;  // d(angle fraction)/dt
      if (tau > 0 && tau < 1)
        speed = profile == MoveProfile::kConstantRate
                    ? 1.0 / move
                    : 30 * tau * tau * (1 - tau) * (1 - tau) / move;
      log.t_s.push_back(t);
      log.accel_raw.emplace_back(0, 0, 1);
      log.gyro_raw.push_back(speed * rot);
    }
    const Eigen::Vector3d g_from = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    auto residual = [&](const Eigen::Matrix<double, 12, 1>& x) {
      models::GyroModel m;
      m.input_units = m.output_units = GyroUnits::kRadPerSecond;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m.matrix(r, c) = x[3 * r + c];
      m.bias = x.tail<3>();
      const Eigen::Quaterniond q = calib::integrate_rotation(log, 0, n - 1, m);
      return Eigen::Vector3d(-(q.conjugate() * g_from));  // g_to is a constant
    };
    Eigen::Matrix<double, 12, 1> x0 = Eigen::Matrix<double, 12, 1>::Zero();
    x0[0] = x0[4] = x0[8] = 1.0;
    const auto J = gyro_motion_jacobian(g_from, rot, move, before, after, profile);
    for (int k = 0; k < 12; ++k) {
      const double h = 1e-5;
      Eigen::Matrix<double, 12, 1> xp = x0, xm = x0;
      xp[k] += h;
      xm[k] -= h;
      const Eigen::Vector3d fd = (residual(xp) - residual(xm)) / (2 * h);
      ASSERT_LT((J.col(k) - fd).norm(), 1e-3 * std::max(1.0, fd.norm()))
          << "parameter " << k << (profile == MoveProfile::kMinimumJerk ? " minimum jerk" : "");
    }
    // The profiles differ in the bias columns (else the check above could not tell them apart).
    const auto other =
        gyro_motion_jacobian(g_from, rot, move, before, after,
                             profile == MoveProfile::kMinimumJerk ? MoveProfile::kConstantRate
                                                                  : MoveProfile::kMinimumJerk);
    EXPECT_GT((other.rightCols<3>() - J.rightCols<3>()).norm(), 1e-2);
  }
}

GyroPlanOptions gyro_plan_for(const sim::ProtocolOptions& p, const sim::ProtocolRecording& rec) {
  GyroPlanOptions o;
  o.protocol = plan_for(p);
  o.gyro_noise_density = p.gyro_noise_density;
  o.move_s = p.move_s;
  // The simulator's moves turn about its own axes (every pose has a random yaw).
  for (std::size_t i = 1; i < rec.orientations.size(); ++i) {
    const Eigen::AngleAxisd aa(rec.orientations[i - 1].conjugate() * rec.orientations[i]);
    o.rotations.push_back(aa.angle() * aa.axis());
  }
  return o;
}

// Seeded recordings fitted by calibrate_accel and calibrate_gyro: the RMS of each
// parameter's error against the RMS of its planned sigma (each seed has its own poses and
// moves). The RMS of n normal draws has a relative error of 1/sqrt(2n): 12 % for 36 runs,
// so 35 % is a 3-sigma bound. 2e-3 rad/s/sqrt(Hz): the angle random walk dominates.
// Returns the ratios empirical / predicted in GyroModel::Params order.
Eigen::Matrix<double, 12, 1> gyro_scatter_over_plan(int runs, bool fit_bias) {
  Eigen::Matrix<double, 12, 1> err2 = Eigen::Matrix<double, 12, 1>::Zero(), pred2 = err2;
  for (int run = 0; run < runs; ++run) {
    auto p = test::physical_protocol(100, 24, 2000 + static_cast<std::uint64_t>(run));
    p.accel_noise_density = 150e-6;
    p.gyro_noise_density = 2e-3;
    const auto rec = sim::simulate_protocol(p);
    GyroPlanOptions po = gyro_plan_for(p, rec);
    po.fit_bias = fit_bias;
    const GyroPlan plan = plan_gyro(po);
    calib::AccelCalibrationOptions ao;
    ao.input_units = ao.output_units = AccelUnits::kG;
    const auto acc = calib::calibrate_accel(rec.log, ao);
    EXPECT_EQ(acc.poses.size(), 24u) << "run " << run;
    calib::GyroCalibrationOptions go;
    go.input_units = GyroUnits::kRadPerSecond;
    go.choose_model = false;  // the bias as the plan takes it
    go.fit_bias = fit_bias;
    const auto gyr = calib::calibrate_gyro(rec.log, acc, go);
    EXPECT_EQ(gyr.motions_used, 23u) << "run " << run;
    err2 += (gyr.model.params() - p.gyro.params()).cwiseAbs2();
    pred2 += plan.sigma.cwiseAbs2();
  }
  const auto& names = gyro_param_names();
  Eigen::Matrix<double, 12, 1> ratio;
  for (int k = 0; k < 12; ++k) {
    const double empirical = std::sqrt(err2[k] / runs), predicted = std::sqrt(pred2[k] / runs);
    ratio[k] = empirical / predicted;
    std::printf("%-5s predicted %.3e  empirical %.3e  ratio %.3f\n", names[k].c_str(), predicted,
                empirical, ratio[k]);
  }
  return ratio;
}

// The bias the still start's mean, as calibrate's default. Over 120 seeds the ratios are
// 0.82-1.05 (the diagonal lowest): the plan runs a little high because, at the threshold
// it chooses under noise, the detector counts the slow start and end of a minimum-jerk
// move as still, so calibrate integrates 2.5-2.9 s, not the planned move + 1.2 s = 3.2 s.
TEST(PlanGyro, PredictedSigmaMatchesTheScatterOfSimulatedFits) {
  const auto ratio = gyro_scatter_over_plan(36, false);
  const auto& names = gyro_param_names();
  for (int k = 0; k < 12; ++k)
    EXPECT_NEAR(ratio[k], 1.0, 0.35) << names[static_cast<std::size_t>(k)];
}

// The bias fitted with the motions (--gyro-bias fit): 12 parameters. Over 120 seeds the M
// ratios are 0.91-1.02 and the bias's 1.14-1.25 (the bias is pinned by the still parts of
// each integration, which the detector makes shorter than the planned 0.6 s). Over 36 seeds a
// single run 3 sigma out moves one entry's ratio by 0.4 (it did, to 1.41, with another draw
// order): the entries are checked pooled (324 values, relative error about 4 %) and the bias per
// axis.
TEST(PlanGyro, PredictedSigmaMatchesTheScatterOfSimulatedFitsWithTheBiasFitted) {
  const auto ratio = gyro_scatter_over_plan(36, true);
  const double pooled = std::sqrt(ratio.tail<9>().cwiseAbs2().mean());
  std::printf("M pooled ratio %.3f\n", pooled);
  EXPECT_NEAR(pooled, 1.0, 0.2);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(ratio[k], 1.0, 0.35) << "b_g"
                                     << "xyz"[k];
}

TEST(PlanGyro, RotationsAboutOneAxisOnlyAreRefusedNamingTheAxes) {
  GyroPlanOptions o;
  o.protocol.poses = 12;
  o.protocol.accel_noise_density = 150e-6;
  o.gyro_noise_density = 1e-3;
  // Gravity turning in the x-y plane: every shortest rotation is about z.
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * kPi * i / 12 * 5;  // 150 deg steps
    o.protocol.directions.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  try {
    (void)plan_gyro(o);
    FAIL() << "rotations about z only accepted";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rotate about x at least once: the x column of M is not pinned"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("rotate about y at least once"), std::string::npos) << what;
  }
}

TEST(PlanGyro, ShortestRotationCarriesOneDirectionOntoTheOther) {
  const Eigen::Vector3d a = Eigen::Vector3d(1, 2, -0.5).normalized();
  for (const Eigen::Vector3d& b :
       {Eigen::Vector3d(-0.3, 0.4, 1).normalized(), a, Eigen::Vector3d(-a)}) {
    const Eigen::Vector3d phi = shortest_rotation(a, b);
    ASSERT_LT((exp_so3(phi) * b - a).norm(), 1e-12) << b.transpose();
    EXPECT_NEAR(phi.norm(), std::acos(std::clamp(a.dot(b), -1.0, 1.0)), 1e-9);
  }
}

// The angle random walk alone (directions noiseless, a still start so long that its bias
// error does not count: it would add T_int/T_start relative), the M sigmas scale with the
// density and as sqrt(move + 1.2 s); the bias's is density/sqrt(still start kept).
TEST(PlanGyro, SigmaScalesWithTheDensityAndTheMoveTime) {
  GyroPlanOptions o;
  o.protocol.poses = 26;
  o.protocol.accel_noise_density = 1e-9;
  o.protocol.still_start_s = 1e8 + 1.2;
  o.gyro_noise_density = 1e-3;
  o.move_s = 1.8;
  const GyroPlan base = plan_gyro(o);
  EXPECT_DOUBLE_EQ(base.integrated_s, 3.0);
  EXPECT_NEAR(base.sigma[0], 1e-3 / std::sqrt(1e8), 1e-15);
  EXPECT_GT(base.sigma.tail<9>().minCoeff(), 0);
  o.gyro_noise_density = 3e-3;
  const GyroPlan noisier = plan_gyro(o);
  EXPECT_LT((noisier.sigma - 3 * base.sigma).cwiseAbs().maxCoeff(), 1e-9 * base.sigma.maxCoeff());
  o.gyro_noise_density = 1e-3;
  o.move_s = 10.8;  // 12 s integrated: twice the angle random walk
  const GyroPlan slower = plan_gyro(o);
  EXPECT_LT((slower.sigma.tail<9>() - 2 * base.sigma.tail<9>()).cwiseAbs().maxCoeff(),
            1e-6 * base.sigma.tail<9>().maxCoeff());
  // Fitting the bias too costs precision on M and gives the bias from the motions.
  o.move_s = 1.8;
  o.fit_bias = true;
  const GyroPlan fitted = plan_gyro(o);
  ASSERT_EQ(fitted.covariance.rows(), 12);
  EXPECT_GT(fitted.sigma[0], 0);
  EXPECT_NE(fitted.sigma[0], base.sigma[0]);
}

}  // namespace
}  // namespace plumb::plan

namespace plumb::plan {
namespace {

// plan --acc-model: the extra terms' planned 1-sigma against the sigma the fit reports on
// simulated recordings of the same poses (the fit's is checked for calibration over 50
// seeds in AccelUncertainty.*).
TEST(AccelPlan, ExtendedModelSigmaMatchesTheFitsOwn) {
  for (auto kind : {models::AccelModelKind::kQuadratic, models::AccelModelKind::kAsymmetric}) {
    double ratio_sum = 0;
    int ratios = 0;
    for (std::uint64_t seed = 61; seed < 66; ++seed) {
      sim::ProtocolOptions s;
      s.seed = seed;
      s.poses = 30;
      s.rate_hz = 100;
      s.still_start_s = 4;  // like the others: the plan's default
      s.hold_s = 4;
      s.move_s = 2;
      s.shuffle_poses = true;
      s.accel.kind = kind;
      test::add_seed_accel_errors(s.accel);
      s.accel_noise_density = 150e-6;
      s.with_gyro = false;
      const auto rec = sim::simulate_protocol(s);
      calib::AccelCalibrationOptions ao;
      ao.fit.model = kind;
      ao.detector.min_still_start_s = 3;
      ao.threshold_factor = 8;
      const auto cal = calib::calibrate_accel(rec.log, ao);
      ASSERT_EQ(cal.poses.size(), 30u);
      AccelPlanOptions p;
      p.poses = 30;
      p.hold_s = 4;
      p.rate_hz = 100;
      p.accel_noise_density = 150e-6;
      p.model = kind;
      for (const auto& q : rec.orientations)
        p.directions.push_back(q.conjugate() * Eigen::Vector3d::UnitZ());
      const auto plan = plan_accel(p);
      ASSERT_EQ(plan.extra_sigma.size(), 3);
      for (int k = 0; k < 3; ++k) {
        const double r = cal.fit.extra_sigma[k] / plan.extra_sigma[k];
        EXPECT_GT(r, 0.6) << models::to_string(kind) << " seed " << seed << " " << k;
        EXPECT_LT(r, 1.6) << models::to_string(kind) << " seed " << seed << " " << k;
        ratio_sum += r;
        ++ratios;
      }
    }
    const double mean = ratio_sum / ratios;
    std::printf("[ plan ] %s: fit's sigma / planned sigma, mean over 15: %.3f\n",
                std::string(models::to_string(kind)).c_str(), mean);
    EXPECT_NEAR(mean, 1.0, 0.25) << models::to_string(kind);
  }
}

TEST(AccelPlan, TemperatureModelCannotBePlanned) {
  AccelPlanOptions p;
  p.accel_noise_density = 150e-6;
  p.model = models::AccelModelKind::kTemperature;
  EXPECT_THROW((void)plan_accel(p), InputError);
}

}  // namespace
}  // namespace plumb::plan
