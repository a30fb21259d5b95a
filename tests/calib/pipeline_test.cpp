// calib::calibrate, the pipeline every front end uses: the same numbers as its stages run one
// by one, the blocks the file gets, the options refused with an error (never an abort), and
// the refusals' remedies.

#include "plumb/calib/pipeline.hpp"

#include <gtest/gtest.h>

#include "plumb/core/error.hpp"
#include "plumb/plumb.hpp"
#include "plumb/sim/mag_simulator.hpp"
#include "support/protocol_options.hpp"
#include "support/test_support.hpp"

namespace plumb::calib {
namespace {

io::ImuLog noisy_protocol(int poses, std::uint64_t seed) {
  auto o = test::physical_protocol(100, poses, seed);
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 2e-4;
  return sim::simulate_protocol(o).log;
}

TEST(Pipeline, EqualsItsStagesRunOneByOne) {
  const io::ImuLog log = noisy_protocol(24, 4);
  const CalibrationResult r = calibrate(log);
  ASSERT_TRUE(r.accel && r.gyro);
  EXPECT_FALSE(r.mag);
  const AccelCalibration acc = calibrate_accel(log, AccelCalibrationOptions{});
  const GyroCalibration gyr = calibrate_gyro(log, acc, GyroCalibrationOptions{});
  EXPECT_EQ(r.accel->fit.model.params(), acc.fit.model.params());
  EXPECT_EQ(r.gyro->model.params(), gyr.model.params());
  // The file's blocks are the stages' blocks.
  ASSERT_TRUE(r.calibration.accelerometer && r.calibration.gyroscope);
  EXPECT_EQ(io::to_yaml(r.calibration), [&] {
    models::ImuCalibration c;
    c.generator = r.calibration.generator;
    c.accelerometer = accel_block(acc);
    c.gyroscope = gyro_block(gyr);
    return io::to_yaml(c);
  }());
  ASSERT_TRUE(r.calibration.accelerometer->fit);
  EXPECT_TRUE(r.calibration.accelerometer->fit->rmse_held_out);
  EXPECT_LT(r.calibration.accelerometer->fit->rmse_after, 2e-4);
  EXPECT_LT(r.gyro->rms_after_deg, 0.1);
}

TEST(Pipeline, TheUmbrellaApiRoundTripsThroughAFile) {
  test::TempDir dir;
  const io::ImuLog log = noisy_protocol(20, 5);
  const plumb::CalibrationResult r = plumb::calibrate(log);
  const std::string path = dir.path("calib.yaml");
  plumb::write_calibration(r.calibration, path);
  const plumb::ImuCalibration back = plumb::load_calibration(path);
  ASSERT_TRUE(back.accelerometer && back.gyroscope);
  EXPECT_TRUE(test::near_vec(r.calibration.accelerometer->model.params(),
                             back.accelerometer->model.params(), 1e-9));
  EXPECT_TRUE(test::near_vec(r.calibration.gyroscope->model.params(),
                             back.gyroscope->model.params(), 1e-9));
}

TEST(Pipeline, OptionsOutOfRangeAreAnInputErrorNotAnAbort) {
  const io::ImuLog log = noisy_protocol(12, 6);
  for (double window : {0.0, -1.0}) {
    CalibrationOptions o;
    o.accel.detector.window_s = window;
    EXPECT_THROW(calibrate(log, o), InputError) << window;
  }
  CalibrationOptions o;
  o.accel.sweep_factors.clear();
  EXPECT_THROW(calibrate(log, o), InputError);
  o = CalibrationOptions{};
  o.mag.field_norm = -1;
  EXPECT_THROW(calibrate(log, o), InputError);
  detect::PoseDetectionOptions d;
  d.detector.window_s = 0;
  EXPECT_THROW(detect::detect_poses(log, d), InputError);
}

TEST(Pipeline, AGivenAccelerometerModelIsKeptAndTheGyroscopeFittedAgainstIt) {
  const auto po = test::physical_protocol(100, 16, 7);
  const auto sim = sim::simulate_protocol(po);
  CalibrationOptions o;
  o.accel_model_given = po.accel;
  const CalibrationResult r = calibrate(sim.log, o);
  EXPECT_TRUE(r.accel_given);
  ASSERT_TRUE(r.calibration.accelerometer && r.calibration.gyroscope);
  EXPECT_EQ(r.calibration.accelerometer->model.params(), po.accel.params());
  EXPECT_FALSE(r.calibration.accelerometer->fit);  // given, not fitted: no fit figures
  EXPECT_LT(r.gyro->rms_after_deg, 0.05);
}

TEST(Pipeline, WithoutTheAccelerometerTheMagnetometerIsCalibratedAlone) {
  sim::MagTumbleOptions mo;
  const auto tumble = sim::simulate_mag_tumble(mo);
  CalibrationOptions o;
  // A tumble has no still poses: the accelerometer's refusal says the magnetometer can go alone.
  try {
    (void)calibrate(tumble.log, o);
    ADD_FAILURE() << "a tumble without still poses was calibrated";
  } catch (const DataError& e) {
    EXPECT_EQ(e.remedy(), Remedy::kMagnetometerAlone) << e.what();
  }
  o.calibrate_accel = false;
  const CalibrationResult r = calibrate(tumble.log, o);
  EXPECT_FALSE(r.accel);
  ASSERT_TRUE(r.mag && r.calibration.magnetometer);
  EXPECT_FALSE(r.calibration.magnetometer->model.aligned_to_accelerometer);
  o.calibrate_mag = false;
  EXPECT_THROW(calibrate(tumble.log, o), InputError);  // nothing left to calibrate
}

}  // namespace
}  // namespace plumb::calib

namespace plumb::calib {
namespace {

// The bundled example against the truth it was simulated from: every accelerometer and
// gyroscope parameter within 3 of the sigma the calibration reports, with the bias walk the
// simulation added (a normal error's odds of 3e-3 a parameter; 21 parameters).
TEST(Pipeline, TheBundledExampleRecoversItsTruthWithinThreeSigma) {
  const std::string dir = std::string(PLUMB_SOURCE_DIR) + "/examples/";
  const auto truth = io::read_calibration(dir + "mems_protocol_truth.yaml");
  const io::ImuLog log = io::read_log(dir + "mems_protocol.csv");
  const auto r = calibrate(log);
  const auto& a = *r.calibration.accelerometer;
  const auto& ta = truth.accelerometer->model;
  ASSERT_EQ(a.model.output_units, ta.output_units);
  ASSERT_TRUE(a.sigma);
  const auto p = a.model.params(), tp = ta.params();
  // The truth's bias is the bias at the start; the simulation lets it walk (plumb simulate's
  // 1e-5 g/s/sqrt(Hz), the example's generator), and the poses see its mean over the log,
  // whose standard deviation is K*sqrt(T/3): that adds to the fit's own sigma.
  const double walk_g = 1e-5 * std::sqrt(log.duration_s() / 3.0);
  for (int k = 0; k < 9; ++k) {
    const double walk = k < 3 ? walk_g / ta.scale[k] : 0.0;  // in counts
    const double sigma = std::hypot((*a.sigma)[k], walk);
    EXPECT_LT(std::abs(p[k] - tp[k]), 3.0 * sigma)
        << "accelerometer parameter " << k << ": " << p[k] << " vs " << tp[k] << ", sigma "
        << sigma;
  }
  const auto& g = *r.calibration.gyroscope;
  const auto& tg = truth.gyroscope->model;
  ASSERT_TRUE(g.sigma);
  const double to_out = gyro_factor(tg.output_units, g.model.output_units);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(std::abs(g.model.bias[k] - tg.bias[k]), 3.0 * (*g.sigma)[k]) << "gyro bias " << k;
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(std::abs(g.model.matrix(i, c) - to_out * tg.matrix(i, c)),
                3.0 * (*g.sigma)[3 + 3 * i + c])
          << "gyro matrix (" << i << ", " << c << ")";
}

}  // namespace
}  // namespace plumb::calib
