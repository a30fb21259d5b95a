// A real ArduPilot DataFlash log (tests/data/dataflash/backend_log_80k.bin, its first 80 KiB;
// SOURCE.md there): every IMU, MAG and PARM field as the independent decoder
// (tests/dataflash/dataflash_dump.py) decodes it, what inspect lists, the cut said in one line.

#include <gtest/gtest.h>

#include <string>

#include "dataflash/python_dump.hpp"
#include "plumb/formats/autopilot_export.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/dataflash_reader.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

using namespace python_decoder;

const std::string kLog =
    std::string(PLUMB_SOURCE_DIR) + "/tests/data/dataflash/backend_log_80k.bin";

TEST(DataflashRealLog, EverySensorAndParameterFieldIsWhatTheIndependentDecoderReads) {
  std::string why;
  const std::vector<Decoded> theirs = decode_with_python(kLog, why);
  if (!why.empty()) PLUMB_SKIP_UNLESS_CI("skipped: " + why);
  DataflashReader reader(kLog);
  DataflashMessage m;
  std::size_t i = 0, fields = 0, mismatched = 0;
  while (reader.next(m)) {
    const std::string& n = m.format->name;
    if (n != "IMU" && n != "MAG" && n != "PARM") continue;
    ASSERT_LT(i, theirs.size());
    const Decoded& d = theirs[i++];
    ASSERT_EQ(d.name, n);
    for (const auto& f : m.format->fields) {
      ++fields;
      mismatched += f.numeric ? !same(field(d, f.name), m.number(f))
                              : field(d, f.name) != std::string(m.text(f));
    }
  }
  EXPECT_EQ(i, theirs.size());
  EXPECT_EQ(i, 20u + 8u + 1077u);
  EXPECT_GT(fields, 4000u);
  EXPECT_EQ(mismatched, 0u);
  EXPECT_EQ(reader.skipped_summary(), "");
  EXPECT_NE(reader.damage().find(kLog + ": cut short at byte "), std::string::npos)
      << reader.damage();
}

TEST(DataflashRealLog, InspectListsBothInstancesAfterArduPilotsCalibration) {
  const DataflashContents c = list_dataflash(kLog);
  EXPECT_EQ(c.parameters, 1077u);
  EXPECT_GT(c.unit_messages, 0u);
  EXPECT_FALSE(c.damage.empty());
  int sensors = 0;
  for (const auto& t : c.topics) {
    if (t.stage == AutopilotStage::kNotAutopilot) continue;
    ++sensors;
    EXPECT_EQ(t.stage, AutopilotStage::kCorrected) << t.name;
    EXPECT_EQ(t.messages, t.name == "IMU" ? 10u : 4u) << t.name << ":" << t.instance;
    if (t.name == "IMU") EXPECT_EQ(t.units, "GyrX rad/s, AccX m/s/s");
  }
  EXPECT_EQ(sensors, 4);
  const ImuLog log = read_log(kLog);
  EXPECT_EQ(log.imu_source.message, "IMU:0");
  EXPECT_EQ(log.size(), 10u);
  EXPECT_EQ(log.mag_raw.size(), 4u);
  EXPECT_NEAR(log.mag_raw[0][2], 0.454, 1e-12);  // MagZ 454 mGauss
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("cut short"), std::string::npos);
  // 0.4 s of samples hold no still interval: inspect lists the file, then says so (exit 3).
  const auto r = test::run_cli("inspect " + kLog);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("no still interval"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("firmware: ArduCopter V4.6.2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("MagX Gauss x 0.001"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("IMU read from IMU:0: after the autopilot's calibration"), std::string::npos)
      << r.out;
}

TEST(DataflashRealLog, ItsParametersGiveArduPilotsCalibrationOfTheSecondInstance) {
  const auto p = dataflash_parameters(kLog);
  const auto rec = formats::ardupilot_recorded_calibration(p, kLog, 1, 1, 1);
  ASSERT_TRUE(rec.gyro_offset && rec.mag_offset && rec.mag_matrix);
  EXPECT_EQ((*rec.gyro_offset)[0], p.at("INS_GYR2OFFS_X"));
  EXPECT_EQ((*rec.mag_offset)[1], -p.at("COMPASS_OFS2_Y") * 1e-3);
  EXPECT_EQ((*rec.mag_matrix)(0, 0), p.at("COMPASS_DIA2_X"));
}

}  // namespace
}  // namespace plumb::io
