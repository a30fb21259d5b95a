// A simulated protocol and a simulated warm-up written as a PX4 ULog (sensor_accel:0 and
// sensor_gyro:0, float32 in m/s² and rad/s, as PX4's drivers log them): the independent reader
// (@foxglove/ulog) reads every sample back as written, the protocol calibrates as its CSV twin
// holding the very same numbers, and the warm-up's thermal fit holds its truth. The writer is
// this test's own, from the format specification
// (https://docs.px4.io/main/en/dev_log/ulog_file_format.html); it is trusted only because the
// independent reader agrees with it sample for sample.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "calib/thermal_truth.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/sim/warmup_simulator.hpp"
#include "support/protocol_options.hpp"
#include "support/test_support.hpp"
#include "ulog/foxglove_dump.hpp"

namespace plumb::io {
namespace {

constexpr std::uint32_t kAccelId = 2490378, kGyroId = 2490386;

// One sample as the files hold it: microseconds and float32 readings.
struct Sample {
  std::uint64_t t_us;
  float a[3], w[3], temp;
};

class UlogWriter {
 public:
  explicit UlogWriter(const std::string& path) : f_(path, std::ios::binary) {
    f_.write("ULog\x01\x12\x35\x01", 8);
    put<std::uint64_t>(header_, 0);
    f_.write(header_.data(), static_cast<std::streamsize>(header_.size()));
    message('B', std::string(40, '\0'));
    for (const char* topic : {"sensor_accel", "sensor_gyro"})
      message('F', std::string(topic) +
                       ":uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;"
                       "float x;float y;float z;float temperature;uint32_t error_count;"
                       "uint8_t[3] clip_counter;uint8_t samples;uint8_t[4] _padding0;");
    subscribe(0, "sensor_accel");
    subscribe(1, "sensor_gyro");
  }

  void add(const Sample& s) {
    data(0, s, kAccelId, s.a);
    data(1, s, kGyroId, s.w);
  }

 private:
  template <class T>
  static void put(std::string& out, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.append(b, sizeof(T));
  }
  void message(char type, const std::string& body) {
    std::string m;
    put<std::uint16_t>(m, static_cast<std::uint16_t>(body.size()));
    m.push_back(type);
    f_.write(m.data(), 3);
    f_.write(body.data(), static_cast<std::streamsize>(body.size()));
  }
  void subscribe(std::uint16_t id, const std::string& topic) {
    std::string body;
    body.push_back('\0');  // multi_id 0
    put<std::uint16_t>(body, id);
    message('A', body + topic);
  }
  void data(std::uint16_t id, const Sample& s, std::uint32_t device, const float* v) {
    std::string body;
    put<std::uint16_t>(body, id);
    put<std::uint64_t>(body, s.t_us);
    put<std::uint64_t>(body, s.t_us);
    put<std::uint32_t>(body, device);
    for (int k = 0; k < 3; ++k) put<float>(body, v[k]);
    put<float>(body, s.temp);
    put<std::uint32_t>(body, 0);
    body.append(4, '\0');  // clip_counter[3], samples
    body.append(4, '\0');  // _padding0
    message('D', body);
  }

  std::ofstream f_;
  std::string header_;
};

// The CLI's simulated part in SI units, as a PX4 board logs it, with a warm-up.
sim::ProtocolRecording simulate_si(std::uint64_t seed) {
  return sim::simulate_protocol(test::autopilot_si_protocol(seed));
}

std::vector<Sample> as_float(const ImuLog& log) {
  std::vector<Sample> out;
  for (std::size_t i = 0; i < log.size(); ++i) {
    Sample s{static_cast<std::uint64_t>(std::llround(log.t_s[i] * 1e6)), {}, {}, 0};
    for (int k = 0; k < 3; ++k) {
      s.a[k] = static_cast<float>(log.accel_raw[i][k]);
      s.w[k] = static_cast<float>(log.gyro_raw[i][k]);
    }
    s.temp = static_cast<float>(log.temp_c[i]);
    out.push_back(s);
  }
  return out;
}

// The CSV twin: each float32 written as the 17 digits of its exact double, the time as the
// ULog reader makes it (microseconds from the first sample, times 1e-6), so both files hold
// the same doubles.
std::string csv_text(const std::vector<Sample>& samples) {
  std::string out = "t,ax,ay,az,gx,gy,gz,temp\n";
  char line[512];
  for (const auto& s : samples) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  static_cast<double>(s.t_us - samples.front().t_us) * 1e-6, double(s.a[0]),
                  double(s.a[1]), double(s.a[2]), double(s.w[0]), double(s.w[1]), double(s.w[2]),
                  double(s.temp));
    out += line;
  }
  return out;
}

// Every written sample, as the independent reader decodes it.
void expect_foxglove_reads(const std::string& ulg, const std::vector<Sample>& samples) {
  std::string why;
  const std::vector<Dumped> theirs = dump_with_foxglove(ulg, why);
  if (!why.empty()) PLUMB_SKIP_UNLESS_CI("skipped: " + why);
  std::size_t accel = 0, gyro = 0, mismatched = 0;
  for (const auto& d : theirs) {
    const bool is_accel = d.key == "sensor_accel 0";
    std::size_t& i = is_accel ? accel : gyro;
    ASSERT_LT(i, samples.size()) << d.key;
    const Sample& s = samples[i++];
    const float* v = is_accel ? s.a : s.w;
    for (const auto& [name, text] : d.fields) {
      if (name == "timestamp_sample") mismatched += std::stoull(text) != s.t_us;
      if (name == "device_id") mismatched += std::stoul(text) != (is_accel ? kAccelId : kGyroId);
      if (name == "temperature") mismatched += std::strtof(text.c_str(), nullptr) != s.temp;
      for (int k = 0; k < 3; ++k)
        if (name == std::string(1, char('x' + k)))
          mismatched += std::strtof(text.c_str(), nullptr) != v[k];
    }
  }
  EXPECT_EQ(accel, samples.size());
  EXPECT_EQ(gyro, samples.size());
  EXPECT_EQ(mismatched, 0u);
}

void expect_same(double a, double b, const char* what, int k) {
  EXPECT_LE(std::abs(a - b), 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-15)
      << what << "[" << k << "]: " << a << " vs " << b;
}

TEST(UlogRoundTrip, ASimulatedProtocolCalibratesAsItsCsvTwin) {
  const std::vector<Sample> samples = as_float(simulate_si(4).log);
  test::TempDir dir;
  const std::string ulg = dir.path("protocol.ulg");
  {
    UlogWriter w(ulg);
    for (const auto& s : samples) w.add(s);
  }
  const std::string csv = dir.write("protocol.csv", csv_text(samples));
  expect_foxglove_reads(ulg, samples);

  const ImuLog from_ulog = read_log(ulg);
  ReadOptions si;
  si.accel_units = AccelUnits::kMetersPerSecond2;
  si.gyro_units = GyroUnits::kRadPerSecond;
  const ImuLog from_csv = read_log(csv, si);
  ASSERT_EQ(from_ulog.size(), samples.size());
  ASSERT_EQ(from_csv.size(), samples.size());
  EXPECT_EQ(from_ulog.imu_source.stage, AutopilotStage::kRaw);
  EXPECT_EQ(from_ulog.imu_source.device_id, kAccelId);

  const calib::CalibrationResult u = calib::calibrate(from_ulog);
  const calib::CalibrationResult c = calib::calibrate(from_csv);
  ASSERT_TRUE(u.accel && c.accel && u.gyro && c.gyro);
  EXPECT_EQ(u.accel->poses.size(), c.accel->poses.size());
  const auto pu = u.calibration.accelerometer->model.params(),
             pc = c.calibration.accelerometer->model.params();
  for (int k = 0; k < models::AccelModel::kNumParams; ++k) expect_same(pu[k], pc[k], "accel", k);
  for (int k = 0; k < 9; ++k)
    expect_same(u.calibration.gyroscope->model.matrix(k), c.calibration.gyroscope->model.matrix(k),
                "gyro M", k);
  for (int k = 0; k < 3; ++k)
    expect_same(u.calibration.gyroscope->model.bias[k], c.calibration.gyroscope->model.bias[k],
                "gyro b", k);
}

// A simulated warm-up (cold start, warming, the bias following a cubic in temperature) as a
// ULog: the independent reader reads it back as written, and its thermal fit holds the truth
// within 3 sigma.
TEST(UlogRoundTrip, AWarmUpFitsWithinThreeSigmaOfTheTruth) {
  sim::WarmupOptions o;
  o.seed = 2;
  const std::vector<Sample> samples = as_float(sim::simulate_warmup(o));
  test::TempDir dir;
  const std::string ulg = dir.path("warmup.ulg");
  {
    UlogWriter w(ulg);
    for (const auto& s : samples) w.add(s);
  }
  expect_foxglove_reads(ulg, samples);
  test::expect_thermal_truth(calib::fit_thermal(read_log(ulg)), o);
}

}  // namespace
}  // namespace plumb::io
