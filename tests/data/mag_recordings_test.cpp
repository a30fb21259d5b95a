// Magnetometer calibration on the public recordings in ../shared/data (each test skips, saying
// so, when its folder is absent). Figures are printed so the report can quote them.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <fstream>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/recordings.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

void print(const char* name, const calib::MagCalibration& c) {
  std::printf(
      "%s: %zu samples, RMS |m|-r %.3f %% (sphere fit) -> %.3f %% (%.3f %% without %zu spikes), "
      "start %.3f %%, cond(A) %.3f, coverage %.0f %%\n  h = (%.4f, %.4f, %.4f)\n",
      name, c.samples, c.rmse_before_percent, c.rmse_after_percent, c.rmse_after_inliers_percent,
      c.rejected, c.rmse_initial_percent, c.condition, 100 * c.coverage, c.model.offset[0],
      c.model.offset[1], c.model.offset[2]);
  if (c.alignment)
    std::printf("  aligned over %zu samples (%s): dip %.2f deg, spread %.2f deg (%.2f unaligned)\n",
                c.alignment->samples, calib::describe(*c.alignment).c_str(), c.alignment->dip_deg,
                c.alignment->dip_spread_deg, c.alignment->dip_spread_before_deg);
}

TEST(MagRecordings, Hmc5883lFullSphereBelowHalfAPercent) {
  PLUMB_REQUIRE_DATA(path, "mpu6050_hmc5883l_sunsided/full-sphere_hmc5883l.csv");
  const io::ImuLog log = io::read_log(path);
  ASSERT_TRUE(log.has_mag());
  const auto cal = calib::calibrate_mag(log, {});
  print("HMC5883L full sphere", cal);
  // SOURCE.md: sphere fit rms 5.5 %, geometric ellipsoid 0.46 %.
  EXPECT_NEAR(cal.rmse_before_percent, 5.5, 0.3);
  EXPECT_LE(cal.rmse_after_percent, 0.5);
  EXPECT_GT(cal.coverage, 0.8);
  // Centre (-0.007, -0.105, 0.020) G at 1090 counts per gauss.
  EXPECT_TRUE(test::near_vec(Eigen::Vector3d(-0.007, -0.105, 0.020) * 1090, cal.model.offset, 5.0));
  EXPECT_NEAR(cal.condition, 1.23, 0.05);
}

// The authors' result (reference_parameters_mag.csv: A row-major, then B; Dorveaux's
// iterative method on noisy_raw_data.csv): calibrated = A·raw + B, so their offset is −A⁻¹·B.
struct Reference {
  Eigen::Matrix3d A;
  Eigen::Vector3d B;
  [[nodiscard]] Eigen::Vector3d offset() const { return -A.inverse() * B; }
};
Reference read_reference(const std::string& path) {
  std::ifstream in(path);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  EXPECT_EQ(v.size(), 12u);
  Reference r;
  for (int k = 0; k < 9; ++k) r.A(k / 3, k % 3) = v[static_cast<std::size_t>(k)];
  for (int k = 0; k < 3; ++k) r.B[k] = v[9 + static_cast<std::size_t>(k)];
  return r;
}

void check_qmc(const char* name, const std::string& path, const Reference& ref,
               double max_rmse_after) {
  const io::ImuLog log = io::read_log(path);
  ASSERT_TRUE(log.has_mag());
  EXPECT_NEAR(log.rate_hz, 50.0, 1e-9);  // the `Fs,50.00` preamble
  const auto cal = calib::calibrate_mag(log, {});
  print(name, cal);
  const Eigen::Vector3d h_ref = ref.offset();
  // Their A maps onto a unit sphere too; compare offsets in calibrated units (fractions of
  // the field) and the shapes AᵀA.
  const Eigen::Vector3d dh = cal.model.matrix * (cal.model.offset - h_ref);
  const Eigen::Matrix3d S = cal.model.matrix.transpose() * cal.model.matrix;
  const Eigen::Matrix3d Sr = ref.A.transpose() * ref.A;
  std::printf(
      "  authors: h = (%.4f, %.4f, %.4f); offset difference %.2f %% of the field, "
      "shape difference %.2f %%\n",
      h_ref[0], h_ref[1], h_ref[2], 100 * dh.norm(), 100 * (S - Sr).norm() / Sr.norm());
  double ss = 0;
  for (const auto& m : log.mag_raw) {
    const double r = (ref.A * m + ref.B).norm() - 1.0;
    ss += r * r;
  }
  std::printf("  authors' parameters on this file: RMS |m|-1 %.3f %%\n",
              100 * std::sqrt(ss / static_cast<double>(log.mag_raw.size())));
  EXPECT_GT(cal.condition, 2.0);                 // axis ratio
  EXPECT_GT(cal.model.offset.norm(), 4 * 1000);  // offset many times the ~1000-count radius
  EXPECT_LT(cal.rmse_after_percent, max_rmse_after);
  EXPECT_LT(cal.rmse_after_percent, 0.5 * cal.rmse_before_percent);
  EXPECT_LT(dh.norm(), 0.05);  // within 5 % of the field of the authors' offset
}

TEST(MagRecordings, Qmc5883lNoisyMatchesTheAuthorsResult) {
  PLUMB_REQUIRE_DATA(path, "qmc5883l_mag_tomisuarez/noisy_raw_data.csv");
  PLUMB_REQUIRE_DATA(refp, "qmc5883l_mag_tomisuarez/reference_parameters_mag.csv");
  check_qmc("QMC5883L noisy", path, read_reference(refp), 7.0);
}

TEST(MagRecordings, Qmc5883lFilteredMatchesTheAuthorsResult) {
  PLUMB_REQUIRE_DATA(path, "qmc5883l_mag_tomisuarez/filtered_raw_data.csv");
  PLUMB_REQUIRE_DATA(refp, "qmc5883l_mag_tomisuarez/reference_parameters_mag.csv");
  check_qmc("QMC5883L filtered", path, read_reference(refp), 3.5);
}

// acc_mag_log.csv has no timestamps (50 Hz assumed), no still start, and the accelerometer
// moves throughout ("tumbled gently"), so its own accelerometer calibration cannot run. The
// alignment uses the accelerometer calibrated on the same repository's acc_log.csv (a
// many-pose static log of, by all appearances, the same board) and, for want of still
// intervals, the samples where |a| is within 2 % of 1 g (mostly gravity, little motion).
TEST(MagRecordings, CkExplorerAlignedToItsAccelerometer) {
  PLUMB_REQUIRE_DATA(path, "ck_explorer_acc_mag/acc_mag_log.csv");
  PLUMB_REQUIRE_DATA(acc_path, "ck_explorer_acc_mag/acc_log.csv");
  const io::ReadOptions ro = test::ck_explorer_read_options();
  const io::ImuLog acc_log = io::read_log(acc_path, ro);
  const auto acc = calib::calibrate_accel(acc_log, test::ck_explorer_accel_options());

  const io::ImuLog log = io::read_log(path, ro);
  ASSERT_TRUE(log.has_mag() && log.has_accel());
  calib::MagAlignmentReference ref;
  ref.accel = acc.fit.model;
  ref.gravity = acc.fit.gravity;
  const auto cal = calib::calibrate_mag(log, {}, &ref);
  print("ck_explorer", cal);
  ASSERT_TRUE(cal.alignment.has_value());
  const Eigen::AngleAxisd aa(cal.alignment->R_a_m);
  std::printf("  R_a_m: %.2f deg about (%.3f, %.3f, %.3f)\n", aa.angle() * kDegPerRad, aa.axis()[0],
              aa.axis()[1], aa.axis()[2]);
  EXPECT_LT(cal.rmse_after_percent, 0.6 * cal.rmse_before_percent);
  EXPECT_LT(cal.alignment->dip_spread_deg, cal.alignment->dip_spread_before_deg);
  EXPECT_LT(cal.alignment->dip_spread_deg, 3.0);
  EXPECT_GT(cal.alignment->samples, 1000u);

  // The same with the raw accelerometer (already in g) as the reference: the alignment
  // hardly depends on the accelerometer's small errors.
  calib::MagAlignmentReference raw;
  raw.accel.input_units = raw.accel.output_units = AccelUnits::kG;
  const auto cal_raw = calib::calibrate_mag(log, {}, &raw);
  print("ck_explorer (raw accelerometer)", cal_raw);
  EXPECT_NEAR(cal_raw.alignment->dip_deg, cal.alignment->dip_deg, 1.0);
}

}  // namespace
}  // namespace plumb
