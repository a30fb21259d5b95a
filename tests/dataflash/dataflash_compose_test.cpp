// ArduPilot logs its IMU after its own calibration (INS_ACCOFFS/INS_ACCSCAL, INS_GYROFFS): a
// calibration of those readings is relative, and composed with the PARM values the log records
// it is the calibration of the sensor itself. Simulated: raw readings from known models, the
// corrected ones ArduPilot would log (with the parameters it would record) written as DataFlash,
// the raw ones as CSV; the composed calibration of the DataFlash log equals the raw CSV's own.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dataflash/simulated_si.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/error.hpp"
#include "plumb/formats/autopilot_export.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/sim/dataflash_writer.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

using namespace dataflash_test;

// What ArduPilot applied before logging: a = s ⊙ (raw − o), w = raw − g.
const Eigen::Vector3d kOffs(0.21, -0.12, 0.33), kScale(1.004, 0.997, 1.002),
    kGyrOffs(0.01, -0.004, 0.002);

// The raw log rounded to float32 as a DataFlash file would hold it, so that both files start
// from the same raw numbers.
ImuLog raw_float_log() {
  ImuLog log = simulate_si(7);
  log.mag_raw.clear();
  log.mag_t_s.clear();
  for (std::size_t i = 0; i < log.size(); ++i) {
    log.accel_raw[i] = log.accel_raw[i].cast<float>().cast<double>();
    log.gyro_raw[i] = log.gyro_raw[i].cast<float>().cast<double>();
  }
  return log;
}

ImuLog corrected(const ImuLog& raw) {
  ImuLog c = raw;
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.accel_raw[i] = kScale.cwiseProduct(raw.accel_raw[i] - kOffs);
    c.gyro_raw[i] = raw.gyro_raw[i] - kGyrOffs;
  }
  return c;
}

std::map<std::string, double> recorded_parameters() {
  std::map<std::string, double> p{{"AHRS_ORIENTATION", 0}, {"INS_TCAL1_ENABLE", 0}};
  for (int k = 0; k < 3; ++k) {
    const std::string a(1, static_cast<char>('X' + k));
    p["INS_ACCOFFS_" + a] = kOffs[k];
    p["INS_ACCSCAL_" + a] = kScale[k];
    p["INS_GYROFFS_" + a] = kGyrOffs[k];
  }
  return p;
}

TEST(DataflashCompose, ACalibrationOfCorrectedReadingsComposedWithParmIsTheRawOnes) {
  const ImuLog raw = raw_float_log();
  test::TempDir dir;
  sim::DataflashWriteOptions o;
  o.parameters = recorded_parameters();
  const std::string bin = dir.path("corrected.bin");
  sim::write_log_dataflash(corrected(raw), bin, o);

  const calib::CalibrationResult rel = calib::calibrate(read_log(bin));
  const calib::CalibrationResult abs = calib::calibrate(raw);
  ASSERT_TRUE(rel.calibration.accelerometer && rel.calibration.gyroscope);
  ASSERT_TRUE(abs.calibration.accelerometer && abs.calibration.gyroscope);
  ASSERT_TRUE(rel.calibration.imu_source && rel.calibration.imu_source->corrected);
  formats::CorrectedSensors which;
  which.accel = which.gyro = true;
  const auto rec = formats::recorded_calibration_of_log(bin, rel.calibration, which);
  ASSERT_TRUE(rec.accel_offset && rec.accel_scale && rec.gyro_offset);
  // The parameters are stored as float32.
  for (int k = 0; k < 3; ++k) EXPECT_EQ((*rec.accel_offset)[k], static_cast<float>(kOffs[k]));
  const models::ImuCalibration composed = formats::compose_with_recorded(rel.calibration, rec, bin);

  // The corrected readings are the raw ones through an affine map the models absorb exactly;
  // what differs is float32's rounding of the corrected readings, 1e-7 of a reading and under a
  // thousandth of the noise, so the fits agree within a hundredth of the raw fit's sigma.
  const auto pa = composed.accelerometer->model.params(),
             pr = abs.calibration.accelerometer->model.params();
  const auto sa = *abs.calibration.accelerometer->sigma;
  for (int k = 0; k < 6; ++k) EXPECT_LE(std::abs(pa[k] - pr[k]), 0.01 * sa[k]) << "accel " << k;
  const auto ga = composed.gyroscope->model.params(),
             gr = abs.calibration.gyroscope->model.params();
  const auto sg = *abs.calibration.gyroscope->sigma;
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(ga[k] - gr[k]), 0.01 * sg[k]) << "gyro b " << k;
}

TEST(DataflashCompose, ExportForArduPilotComposesWithTheLogAndRefusesWithoutIt) {
  const ImuLog raw = raw_float_log();
  test::TempDir dir;
  sim::DataflashWriteOptions o;
  o.parameters = recorded_parameters();
  const std::string bin = dir.path("corrected.bin"), yaml = dir.path("cal.yaml"),
                    parm = dir.path("ap.parm");
  sim::write_log_dataflash(corrected(raw), bin, o);
  auto r = test::run_cli("calibrate " + bin + " -o " + yaml);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("export " + yaml + " -f ardupilot -o " + parm);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("give --log with the log it came from"), std::string::npos) << r.err;
  r = test::run_cli("export " + yaml + " -f ardupilot --log " + bin + " -o " + parm);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = test::slurp(parm);
  EXPECT_NE(text.find("composed with the log's INS_ACCOFFS_*"), std::string::npos) << text;

  // The same parameter refused when ArduPilot rotated the readings.
  o.parameters["AHRS_ORIENTATION"] = 2;
  const std::string rotated = dir.path("rotated.bin");
  sim::write_log_dataflash(corrected(raw), rotated, o);
  r = test::run_cli("export " + yaml + " -f ardupilot --log " + rotated + " -o " + parm);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("AHRS_ORIENTATION = 2"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace plumb::io
