// Magnetometer calibration against simulated ground truth (sim/mag_simulator.hpp).

#include "plumb/calib/mag_calibrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/sim/mag_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using calib::MagCalibrationOptions;
using sim::MagTumbleOptions;

// A soft iron like the QMC5883L recording's: radii about 700, 1100 and 1600 counts, axes
// turned off the sensor's, so A is a full symmetric matrix (axis ratio 2.3, above the 2 at
// which Li & Griffiths' k = 4 constraint stops holding).
Eigen::Matrix3d qmc_like_soft_iron() {
  const Eigen::Matrix3d Q =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return Q * Eigen::Vector3d(1.0 / 700, 1.0 / 1100, 1.0 / 1600).asDiagonal() * Q.transpose();
}

// Magnetometer mounted turned 90 deg about z and tilted a little against the accelerometer.
Eigen::Matrix3d board_rotation() {
  return (Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, -1, 0.5).normalized()))
      .toRotationMatrix();
}

MagTumbleOptions noiseless() {
  MagTumbleOptions o;
  o.soft_iron = qmc_like_soft_iron();
  o.R_a_m = board_rotation();
  o.offset = Eigen::Vector3d(6200, 250, 3450);
  return o;
}

calib::MagAlignmentReference ideal_accel() {
  calib::MagAlignmentReference ref;
  ref.accel.input_units = AccelUnits::kG;
  ref.accel.output_units = AccelUnits::kG;
  ref.gravity = 1.0;
  return ref;
}

double rotation_angle(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

TEST(MagOptions, DefaultsAreValidAndBadOnesAreNamed) {
  std::string why;
  EXPECT_TRUE(MagCalibrationOptions{}.IsValid(&why)) << why;
  MagCalibrationOptions o;
  o.field_norm = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("field_norm"), std::string::npos);
}

TEST(MagEllipsoidSpecificFit, ExactOnAnElongatedEllipsoidFarFromTheOrigin) {
  const auto rec = sim::simulate_mag_tumble(noiseless());
  const auto e = calib::fit_ellipsoid_specific(rec.log.mag_raw);
  ASSERT_TRUE(e.has_value());
  const Eigen::Matrix3d A = qmc_like_soft_iron();
  // Noiseless points on the ellipsoid: the bisection on k reaches the exact quadric.
  EXPECT_TRUE(test::near_vec(rec.truth.offset, e->center, 1e-6));
  EXPECT_LT((e->shape - A.transpose() * A).norm() / (A.transpose() * A).norm(), 1e-9);
}

TEST(MagEllipsoidSpecificFit, AlwaysAnEllipsoidOnNoisyPartialData) {
  // A quarter of the sphere with 5 % noise: a general quadric fit may return a hyperboloid;
  // the ellipsoid-specific fit must not.
  MagTumbleOptions o = noiseless();
  o.noise = 0.05;
  const auto rec = sim::simulate_mag_tumble(o);
  std::vector<Eigen::Vector3d> part;
  for (const auto& m : rec.log.mag_raw) {
    const Eigen::Vector3d f = rec.truth_mag.apply(m);
    if (f.x() > 0.3 && f.y() > -0.2) part.push_back(m);
  }
  ASSERT_GT(part.size(), 100u);
  const auto e = calib::fit_ellipsoid_specific(part);
  ASSERT_TRUE(e.has_value());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e->shape);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(MagCalibrator, NoiselessRecoveryUnaligned) {
  const auto rec = sim::simulate_mag_tumble(noiseless());
  const auto cal = calib::fit_mag(rec.log.mag_raw, {});
  // Tolerances in fractions of the field: the offset error mapped through A, and A relative.
  const Eigen::Matrix3d& At = rec.truth_mag.matrix;
  EXPECT_LT((At * (cal.model.offset - rec.truth.offset)).norm(), 1e-8);
  // Not aligned, A is the symmetric root, which the truth is; A up to a rotation is AᵀA.
  EXPECT_LT((cal.model.matrix - At).norm() / At.norm(), 1e-8);
  EXPECT_LT((cal.model.matrix.transpose() * cal.model.matrix - At.transpose() * At).norm() /
                (At.transpose() * At).norm(),
            1e-8);
  EXPECT_FALSE(cal.model.aligned_to_accelerometer);
  EXPECT_LT(cal.rmse_after_percent, 1e-8);
  EXPECT_GT(cal.rmse_before_percent, 10.0);  // a sphere cannot fit a 2.3:1 ellipsoid
  EXPECT_EQ(cal.rejected, 0u);
  EXPECT_NEAR(cal.condition, 1600.0 / 700.0, 1e-6);
  EXPECT_GT(cal.coverage, 0.85);  // the 120 s path misses a few of the 42 cells
  EXPECT_TRUE(cal.missing_directions.empty());
  EXPECT_EQ(cal.status, FitStatus::kConverged) << cal.solver_message;
}

TEST(MagCalibrator, NoiselessRecoveryAlignedIsExact) {
  const auto rec = sim::simulate_mag_tumble(noiseless());
  const auto ref = ideal_accel();
  const auto cal = calib::calibrate_mag(rec.log, {}, &ref);
  ASSERT_TRUE(cal.alignment.has_value());
  EXPECT_TRUE(cal.model.aligned_to_accelerometer);
  const Eigen::Matrix3d& Mt = rec.truth.matrix;  // R_a_m·A
  EXPECT_LT((cal.model.matrix - Mt).norm() / Mt.norm(), 1e-8);
  EXPECT_LT(rotation_angle(cal.alignment->R_a_m.transpose() * board_rotation()), 1e-8);
  EXPECT_NEAR(cal.alignment->dip_deg, 60.0, 1e-6);
  EXPECT_LT(cal.alignment->dip_spread_deg, 1e-6);
  EXPECT_GT(cal.alignment->dip_spread_before_deg, 1.0);
  EXPECT_EQ(cal.alignment->samples, rec.log.mag_raw.size());
  // Calibrated field along the truth, sample by sample, in the accelerometer frame.
  for (std::size_t i = 0; i < rec.log.mag_raw.size(); i += 97)
    ASSERT_TRUE(test::near_vec(rec.truth.apply(rec.log.mag_raw[i]),
                               cal.model.apply(rec.log.mag_raw[i]), 1e-8));
}

TEST(MagCalibrator, FieldNormScalesTheMatrixOnly) {
  const auto rec = sim::simulate_mag_tumble(noiseless());
  MagCalibrationOptions o;
  o.field_norm = 48.5;  // uT
  const auto cal = calib::fit_mag(rec.log.mag_raw, o);
  EXPECT_LT((cal.model.matrix - 48.5 * rec.truth_mag.matrix).norm() /
                (48.5 * rec.truth_mag.matrix.norm()),
            1e-8);
  EXPECT_NEAR(cal.model.apply(rec.log.mag_raw[10]).norm(), 48.5, 1e-6);
}

// Noise and 1 % spikes. Bound: with N samples and white noise σ per axis (fractions of the
// field), the radial residuals have standard deviation σ, and the Gauss–Newton covariance
// σ²·(JᵀJ)⁻¹ gives each parameter's 1-sigma (reported in offset_sigma, matrix_sigma). For
// uniform coverage of the sphere the offset's is about sqrt(3/N)·σ per axis in field units
// (JᵀJ ≈ N/3·I for the centre), i.e. ≈ 1.1e-4 for N = 6000 and σ = 0.005. The Huber loss
// costs ~5 % efficiency, and the spikes (size 0.3, far beyond the 4σ threshold) each pull
// with at most the threshold, a bias ≤ 0.01·4σ·(asymmetry) ≈ 0.01σ, well inside 1-sigma.
// So every error must lie within 5 reported sigmas, and the reported sigmas within a factor
// 3 of the analytic sqrt(3/N)·σ.
TEST(MagCalibrator, NoiseAndSpikesStayWithinTheNoiseBound) {
  MagTumbleOptions o = noiseless();
  o.noise = 0.005;
  o.spike_fraction = 0.01;
  o.spike_size = 0.3;
  o.accel_noise = 0.002;
  o.mag_time_offset_s = 0.004;  // magnetometer instants between the accelerometer's
  o.seed = 7;
  const auto rec = sim::simulate_mag_tumble(o);
  const auto ref = ideal_accel();
  const auto cal = calib::calibrate_mag(rec.log, {}, &ref);
  const double n = static_cast<double>(rec.log.mag_raw.size());
  const Eigen::Matrix3d& At = rec.truth_mag.matrix;

  // Offset, in field units along the calibrated axes and per raw axis against its sigma.
  const Eigen::Vector3d dh = cal.unaligned.offset - rec.truth.offset;
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(dh[k]), 5 * cal.offset_sigma[k]) << "axis " << k;
    EXPECT_GT(cal.offset_sigma[k], 0.0);
  }
  const double analytic = std::sqrt(3.0 / n) * o.noise;
  EXPECT_LT((At * cal.offset_sigma.asDiagonal()).colwise().norm().maxCoeff(), 3 * analytic);
  EXPECT_LT((At * dh).norm(), 5 * std::sqrt(3.0) * analytic);
  // Soft iron, entry by entry within 5 sigma.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_LE(std::abs(cal.unaligned.matrix(r, c) - At(r, c)), 5 * cal.matrix_sigma(r, c))
          << "A(" << r << "," << c << ")";

  // Spikes: about 1 % of the samples, all counted (a 0.3 spike in a random direction moves
  // |m| by more than 4σ = 0.02 unless nearly tangential).
  std::size_t spikes = 0;
  for (bool s : rec.spike) spikes += s ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(cal.rejected), static_cast<double>(spikes), 0.25 * spikes);
  EXPECT_NEAR(cal.rmse_after_inliers_percent, 100 * o.noise, 0.1 * 100 * o.noise);

  // Alignment: per-pair dot-product noise σ_d ≈ sqrt(σ² + σ_a²); the rotation's error is
  // about σ_d·sqrt(3/N)/(sin of the gravity–field angle spread) ≈ 1e-4 rad; allow 10x.
  ASSERT_TRUE(cal.alignment.has_value());
  const double sd = std::hypot(o.noise, o.accel_noise);
  EXPECT_LT(rotation_angle(cal.alignment->R_a_m.transpose() * board_rotation()),
            10 * sd * std::sqrt(3.0 / n) * 2);
  EXPECT_NEAR(cal.alignment->dip_deg, 60.0, 5 * sd / std::sqrt(n) * kDegPerRad);
  EXPECT_LT(cal.alignment->dip_spread_deg, 2.0);
}

TEST(MagCalibrator, RotationAboutOneAxisIsRefused) {
  MagTumbleOptions o = noiseless();
  o.motion = MagTumbleOptions::Motion::kOneAxis;
  o.noise = 0.002;
  const auto rec = sim::simulate_mag_tumble(o);
  try {
    (void)calib::fit_mag(rec.log.mag_raw, {});
    FAIL() << "a circle of readings cannot pin an ellipsoid";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("one axis only"), std::string::npos) << e.what();
  }
}

TEST(MagCalibrator, TooFewSamplesAreRefused) {
  auto rec = sim::simulate_mag_tumble(noiseless());
  rec.log.mag_raw.resize(20);
  try {
    (void)calib::fit_mag(rec.log.mag_raw, {});
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("only 20 magnetometer samples"), std::string::npos)
        << e.what();
  }
}

TEST(MagCalibrator, MissingDirectionsAreNamed) {
  const auto rec = sim::simulate_mag_tumble(noiseless());
  std::vector<Eigen::Vector3d> part;
  for (const auto& m : rec.log.mag_raw)
    if (rec.truth_mag.apply(m).z() > -0.3) part.push_back(m);  // never -z along the field
  const auto cal = calib::fit_mag(part, {});
  ASSERT_EQ(cal.missing_directions.size(), 1u);
  EXPECT_EQ(cal.missing_directions[0], "-z");
  EXPECT_LT(cal.coverage, 0.95);
  const auto warnings = messages(cal.diagnostics, Severity::kWarning);
  ASSERT_FALSE(warnings.empty());
  EXPECT_EQ(cal.diagnostics[0].code, DiagnosticCode::kCoverage);
  EXPECT_NE(warnings[0].find("no samples with -z along the field"), std::string::npos)
      << warnings[0];
}

TEST(MagCalibrator, AlignmentWithoutTiltIsRefused) {
  // The accelerometer sees one gravity direction: the rotation about it is free.
  const std::size_t n = 500;
  std::vector<Eigen::Vector3d> down(n, Eigen::Vector3d(0, 0, -1)), field(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 0.01 * static_cast<double>(i);
    field[i] = Eigen::Vector3d(0.5 * std::cos(a), 0.5 * std::sin(a), -std::sqrt(0.75));
  }
  EXPECT_THROW((void)calib::align_mag_to_accel(down, field, {}), DataError);
}

// The analytic derivatives the uncertainty propagation uses, against central differences.
TEST(MagUncertainty, JacobiansMatchCentralDifferences) {
  models::MagModel mag;
  mag.offset = Eigen::Vector3d(6200, 250, 3450);
  mag.matrix = qmc_like_soft_iron();
  const Eigen::Matrix3d R = board_rotation();
  const Eigen::Vector3d down = Eigen::Vector3d(0.3, -0.5, -0.8).normalized();
  const Eigen::Vector3d raw = mag.invert(Eigen::Vector3d(0.2, 0.9, -0.4).normalized());
  const double s = 0.7;
  auto residual = [&](const Eigen::Matrix<double, 13, 1>& x) {
    // x = (h, a (6), δθ, s)
    models::MagModel m = mag;
    m.offset = x.head<3>();
    m.matrix << x[3], x[4], x[5], x[4], x[6], x[7], x[5], x[7], x[8];
    const Eigen::Vector3d th = x.segment<3>(9);
    const Eigen::Matrix3d Rt =
        th.norm() > 0 ? Eigen::AngleAxisd(th.norm(), th.normalized()).toRotationMatrix()
                      : Eigen::Matrix3d::Identity();
    return down.dot(Rt * R * m.apply(raw).normalized()) - x[12];
  };
  Eigen::Matrix<double, 13, 1> x0;
  x0 << mag.offset, mag.matrix(0, 0), mag.matrix(0, 1), mag.matrix(0, 2), mag.matrix(1, 1),
      mag.matrix(1, 2), mag.matrix(2, 2), 0, 0, 0, s;
  const auto j = calib::dip_residual_jacobian(down, R, mag, raw);
  Eigen::Matrix<double, 1, 13> analytic;
  analytic << j.mag, j.rotation_dip;
  for (int k = 0; k < 13; ++k) {
    // Steps of about 1e-6 of each parameter's scale.
    const double h = k < 3 ? 1e-3 : k < 9 ? 1e-9 : 1e-6;
    Eigen::Matrix<double, 13, 1> xp = x0, xm = x0;
    xp[k] += h;
    xm[k] -= h;
    const double fd = (residual(xp) - residual(xm)) / (2 * h);
    ASSERT_NEAR(analytic[k], fd, 1e-7 * std::max(1.0, std::abs(fd))) << "parameter " << k;
  }

  // B = Exp(δθ)·R·A.
  auto aligned = [&](const Eigen::Matrix<double, 9, 1>& y) {
    Eigen::Matrix3d A;
    A << y[0], y[1], y[2], y[1], y[3], y[4], y[2], y[4], y[5];
    const Eigen::Vector3d th = y.tail<3>();
    const Eigen::Matrix3d Rt =
        th.norm() > 0 ? Eigen::AngleAxisd(th.norm(), th.normalized()).toRotationMatrix()
                      : Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d B = Rt * R * A;
    Eigen::Matrix<double, 9, 1> v;
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) v[3 * i + c] = B(i, c);
    return v;
  };
  const Eigen::Matrix<double, 9, 1> y0 = x0.segment<9>(3);
  const Eigen::Matrix<double, 9, 9> G = calib::aligned_matrix_jacobian(R, mag.matrix);
  for (int k = 0; k < 9; ++k) {
    const double h = k < 6 ? 1e-9 : 1e-6;
    Eigen::Matrix<double, 9, 1> yp = y0, ym = y0;
    yp[k] += h;
    ym[k] -= h;
    const Eigen::Matrix<double, 9, 1> fd = (aligned(yp) - aligned(ym)) / (2 * h);
    ASSERT_LT((G.col(k) - fd).norm(), 1e-7 * std::max(1e-3, fd.norm())) << "parameter " << k;
  }
}

// Calibrated uncertainty: over 30 seeded tumbles (1 % noise, 3000 samples each), the
// fraction of errors within their reported 2-sigma. For Gaussian errors and a right
// covariance it is 0.954; with 30·9 values (correlated within a tumble) its spread is about
// 0.013-0.02, so 0.90-0.99 holds by more than 2.5 of those, and a covariance 30 % too small
// (0.87) or too large (0.995) fails. The rotation has 90 values (spread about 0.022).
// Without the correction of A's noise bias (1 − 2σ², see the header) A's diagonal sat a
// third of a sigma low and A's fraction fell to 0.917, R·A's to 0.904; over 200 tumbles the
// RMS of error/sigma is now 0.96-1.10 for every parameter and their means within ±0.25.
TEST(MagUncertainty, TwoSigmaCoverageOverSeededTumbles) {
  const auto ref = ideal_accel();
  int inside_h = 0, inside_a = 0, inside_b = 0, inside_r = 0;
  int count_h = 0, count_a = 0, count_b = 0, count_r = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    MagTumbleOptions o = noiseless();
    o.duration_s = 60;
    o.noise = 0.01;
    o.accel_noise = 0.003;
    o.seed = seed;
    const auto rec = sim::simulate_mag_tumble(o);
    const auto cal = calib::calibrate_mag(rec.log, {}, &ref);
    ASSERT_TRUE(cal.alignment.has_value());
    const Eigen::Matrix3d& At = rec.truth_mag.matrix;
    for (int k = 0; k < 3; ++k, ++count_h) {
      ASSERT_GT(cal.offset_sigma[k], 0.0);
      inside_h +=
          std::abs(cal.unaligned.offset[k] - rec.truth.offset[k]) <= 2 * cal.offset_sigma[k];
    }
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c, ++count_a)
        inside_a += std::abs(cal.unaligned.matrix(r, c) - At(r, c)) <= 2 * cal.matrix_sigma(r, c);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c, ++count_b)
        inside_b += std::abs(cal.model.matrix(r, c) - rec.truth.matrix(r, c)) <=
                    2 * cal.model_matrix_sigma(r, c);
    // R_true = Exp(δθ)·R̂.
    const Eigen::AngleAxisd d(board_rotation() * cal.alignment->R_a_m.transpose());
    const Eigen::Vector3d dth = d.angle() * d.axis();
    for (int k = 0; k < 3; ++k, ++count_r)
      inside_r += std::abs(dth[k]) <= 2 * cal.alignment->rotation_sigma_rad[k];
  }
  const auto frac = [](int in, int n) { return static_cast<double>(in) / n; };
  const double fh = frac(inside_h, count_h), fa = frac(inside_a, count_a);
  const double fha = frac(inside_h + inside_a, count_h + count_a);
  const double fb = frac(inside_b, count_b), fr = frac(inside_r, count_r);
  std::printf("2-sigma coverage: offset %.3f, A %.3f, both %.3f; R*A %.3f; rotation %.3f\n", fh, fa,
              fha, fb, fr);
  EXPECT_GE(fha, 0.90);
  EXPECT_LE(fha, 0.99);
  EXPECT_GE(fb, 0.90);
  EXPECT_LE(fb, 0.99);
  EXPECT_GE(fr, 0.87);
  EXPECT_LE(fr, 0.99);
}

TEST(MagCalibrationFile, BlockRoundTripsAndIsStrict) {
  models::ImuCalibration f;
  models::MagBlock b;
  b.model.offset = Eigen::Vector3d(6195.5, 252.25, 3476.125);
  b.model.matrix << 1.1e-3, 2e-5, -3e-5, 2e-5, 9e-4, 1e-5, -3e-5, 1e-5, 6.3e-4;
  b.model.field_norm = 48.5;
  b.model.input_units = MagUnits::kCounts;
  b.fit = models::MagFitInfo{22743, 12, 16.1, 2.8, 0.976};
  f.magnetometer = b;
  const std::string text = io::to_yaml(f);
  const auto back = io::parse_calibration(text, "t.yaml");
  ASSERT_TRUE(back.magnetometer.has_value());
  const auto& m = back.magnetometer->model;
  EXPECT_TRUE(test::near_vec(b.model.offset, m.offset, 1e-9));
  EXPECT_LT((m.matrix - b.model.matrix).norm(), 1e-14);
  EXPECT_EQ(m.field_norm, 48.5);
  EXPECT_FALSE(m.aligned_to_accelerometer);
  EXPECT_FALSE(back.magnetometer->dip_deg.has_value());
  ASSERT_TRUE(back.magnetometer->fit.has_value());
  EXPECT_EQ(back.magnetometer->fit->samples, 22743u);
  EXPECT_EQ(back.magnetometer->fit->rejected, 12u);
  EXPECT_DOUBLE_EQ(back.magnetometer->fit->rmse_after, 2.8);

  EXPECT_FALSE(back.magnetometer->sigma.has_value());

  // Aligned, with a dip and 1-sigma values.
  f.magnetometer->model.matrix = board_rotation() * b.model.matrix;
  f.magnetometer->model.aligned_to_accelerometer = true;
  f.magnetometer->dip_deg = 64.25;
  models::MagSigma sg;
  sg.offset = Eigen::Vector3d(0.52, 0.61, 0.375);
  sg.matrix << 1e-6, 2e-7, 3e-7, 2.5e-7, 1.5e-6, 4e-7, 3.5e-7, 4.5e-7, 9e-7;
  sg.rotation_deg = Eigen::Vector3d(0.021, 0.034, 0.0125);
  sg.dip_deg = 0.0078;
  f.magnetometer->sigma = sg;
  const auto back2 = io::parse_calibration(io::to_yaml(f), "t.yaml");
  EXPECT_TRUE(back2.magnetometer->model.aligned_to_accelerometer);
  EXPECT_DOUBLE_EQ(*back2.magnetometer->dip_deg, 64.25);
  ASSERT_TRUE(back2.magnetometer->sigma.has_value());
  const auto& s2 = *back2.magnetometer->sigma;
  EXPECT_EQ(s2.offset, sg.offset);
  EXPECT_EQ(s2.matrix, sg.matrix);
  ASSERT_TRUE(s2.rotation_deg.has_value());
  EXPECT_EQ(*s2.rotation_deg, *sg.rotation_deg);
  EXPECT_EQ(*s2.dip_deg, *sg.dip_deg);

  auto expect_error = [](const std::string& yaml, const std::string& what) {
    try {
      (void)io::parse_calibration(yaml, "t.yaml");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string head = "format: plumb-calibration/1\nmagnetometer:\n";
  const std::string ok =
      "  input_units: counts\n  offset: [1, 2, 3]\n  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
      "  field_norm: 1\n  aligned_to_accelerometer: false\n";
  EXPECT_NO_THROW((void)io::parse_calibration(head + ok, "t.yaml"));
  expect_error(head + ok + "  colour: red\n", "magnetometer: unknown key 'colour'");
  expect_error(head +
                   "  input_units: counts\n  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
                   "  field_norm: 1\n  aligned_to_accelerometer: false\n",
               "magnetometer: missing key 'offset'");
  expect_error(head + ok + "  fit: {samples: 3}\n", "magnetometer.fit: missing key 'rejected'");
  expect_error(head +
                   "  input_units: counts\n  offset: [1, 2, 3]\n"
                   "  matrix: [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]\n  field_norm: 1\n"
                   "  aligned_to_accelerometer: false\n",
               "must be symmetric");
  // The sigma block: kind-checked, finite, known keys, no rotation for an unaligned block.
  const std::string sig = "  sigma: {offset: [1, 2, 3], matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]";
  EXPECT_NO_THROW((void)io::parse_calibration(head + ok + sig + "}\n", "t.yaml"));
  expect_error(head + ok + sig + ", colour: red}\n", "magnetometer.sigma: unknown key 'colour'");
  expect_error(head + ok + "  sigma: {matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n",
               "magnetometer.sigma: missing key 'offset'");
  expect_error(
      head + ok + "  sigma: {offset: [1, .nan, 3], matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n",
      "magnetometer.sigma.offset: expected a finite number");
  expect_error(head + ok + "  sigma: {offset: [1, 2, 3], matrix: [1, 2, 3]}\n",
               "magnetometer.sigma.matrix: expected a list of 3 numbers");
  expect_error(head + ok + "  sigma: {offset: x, matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n",
               "magnetometer.sigma.offset: expected a list of 3 numbers");
  expect_error(head + ok + "  sigma: [1, 2]\n", "magnetometer.sigma: expected a mapping of keys");
  expect_error(head + ok + sig + ", rotation_deg: [1, 1, 1]}\n",
               "magnetometer.sigma: 'rotation_deg' belongs to an aligned magnetometer only");
  expect_error(
      head + ok + "  sigma: {offset: [1, -2, 3], matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n",
      "magnetometer.sigma: a 1-sigma must not be negative");
  std::string aligned = ok;
  aligned.replace(aligned.find("false"), 5, "true");
  EXPECT_NO_THROW((void)io::parse_calibration(
      head + aligned + sig + ", rotation_deg: [1, 1, 1], dip_deg: 0.1}\n", "t.yaml"));
  expect_error(head + aligned + sig + ", rotation_deg: [1, 1]}\n",
               "magnetometer.sigma.rotation_deg: expected a list of 3 numbers");
  expect_error(head + aligned + sig + ", dip_deg: .inf}\n",
               "magnetometer.sigma.dip_deg: expected a finite number");
}

}  // namespace
}  // namespace plumb
