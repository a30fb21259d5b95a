// A log as the DataFlash messages ArduPilot writes (see the header for their layouts).

#include "plumb/sim/dataflash_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"
#include "plumb/io/atomic_file.hpp"

namespace plumb::sim {
namespace {

enum Type : std::uint8_t {
  kFmt = 128,
  kParm = 64,
  kImu = 65,
  kMag = 66,
  kAcc = 67,
  kGyr = 68,
  kUnit = 177,
  kFmtu = 178,
  kMult = 179,
};

// The bytes of one message, little-endian.
class Message {
 public:
  explicit Message(std::uint8_t type) { out_ = {'\xA3', '\x95', static_cast<char>(type)}; }
  template <typename T>
  Message& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    out_.append(b, sizeof(T));
    return *this;
  }
  Message& chars(std::string_view s, std::size_t n) {
    std::string f(s.substr(0, n));
    f.resize(n, '\0');
    out_ += f;
    return *this;
  }
  [[nodiscard]] const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

std::size_t payload_bytes(std::string_view format) {
  std::size_t n = 0;
  for (char c : format)
    n += std::string_view("bBM").find(c) != std::string_view::npos      ? 1
         : std::string_view("hHcC").find(c) != std::string_view::npos   ? 2
         : std::string_view("iIfeEL").find(c) != std::string_view::npos ? 4
         : std::string_view("dqQ").find(c) != std::string_view::npos    ? 8
         : c == 'n'                                                     ? 4
         : c == 'N'                                                     ? 16
                                                                        : 64;
  return n;
}

void fmt_message(std::string& out, std::uint8_t type, std::string_view name,
                 std::string_view format, std::string_view labels) {
  Message m(kFmt);
  m.put<std::uint8_t>(type).put<std::uint8_t>(static_cast<std::uint8_t>(3 + payload_bytes(format)));
  m.chars(name, 4).chars(format, 16).chars(labels, 64);
  out += m.bytes();
}

struct Layout {
  std::string name;  // as written (IMU2 for the second instance of a legacy log)
  const char* format;
  const char* labels;
  const char* units = "";  // FMTU's unit and multiplier ids; none in legacy logs
  const char* mults = "";
};

// The messages' layouts for this log's generation.
struct Layouts {
  Layout imu, mag, acc, gyr, parm;
};

Layouts layouts(const DataflashWriteOptions& o) {
  const std::string n = o.instance == 0 ? "" : std::to_string(o.instance + 1);
  if (o.legacy)
    return {
        {"IMU" + n, "IffffffIIf", "TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,ErrG,ErrA,Temp", "", ""},
        {"MAG" + n, "Ihhhhhhhhh", "TimeMS,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOfsX,MOfsY,MOfsZ", "", ""},
        {"ACC" + std::to_string(o.instance + 1), "QQfff", "TimeUS,SampleUS,AccX,AccY,AccZ", "", ""},
        {"GYR" + std::to_string(o.instance + 1), "QQfff", "TimeUS,SampleUS,GyrX,GyrY,GyrZ", "", ""},
        {"PARM", "Nf", "Name,Value", "", ""}};
  return {{"IMU", "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz",
           "s#EEEooo--O--zz", "F-000000-----00"},
          {"MAG", "QBhhhhhhhhhBI", "TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S",
           "s#GGGGGGGGG-s", "F-CCCCCCCCC-C"},
          {"ACC", "QBQfff", "TimeUS,I,SampleUS,AccX,AccY,AccZ", "s#sooo", "F-F000"},
          {"GYR", "QBQfff", "TimeUS,I,SampleUS,GyrX,GyrY,GyrZ", "s#sEEE", "F-F000"},
          {"PARM", "QNff", "TimeUS,Name,Value,Default", "s---", "F---"}};
}

// UNIT, MULT and FMTU: what ArduPilot writes so a reader can state each field's unit.
void units(std::string& out, const Layouts& l, bool batch) {
  fmt_message(out, kUnit, "UNIT", "QbZ", "TimeUS,Id,Label");
  fmt_message(out, kMult, "MULT", "Qbd", "TimeUS,Id,Mult");
  fmt_message(out, kFmtu, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds");
  for (const auto& [id, label] : {std::pair{'s', "s"},
                                  {'#', "instance"},
                                  {'E', "rad/s"},
                                  {'o', "m/s/s"},
                                  {'G', "Gauss"},
                                  {'O', "degC"},
                                  {'z', "Hz"},
                                  {'-', ""}})
    out += Message(kUnit).put<std::uint64_t>(0).put<std::int8_t>(id).chars(label, 64).bytes();
  for (const auto& [id, mult] : {std::pair{'-', 0.0}, {'F', 1e-6}, {'0', 1.0}, {'C', 1e-3}})
    out += Message(kMult).put<std::uint64_t>(0).put<std::int8_t>(id).put<double>(mult).bytes();
  auto fmtu = [&](std::uint8_t type, const Layout& x) {
    out += Message(kFmtu)
               .put<std::uint64_t>(0)
               .put<std::uint8_t>(type)
               .chars(x.units, 16)
               .chars(x.mults, 16)
               .bytes();
  };
  fmtu(kParm, l.parm);
  if (batch) {
    fmtu(kAcc, l.acc);
    fmtu(kGyr, l.gyr);
  } else {
    fmtu(kImu, l.imu);
  }
  fmtu(kMag, l.mag);
}

struct Factors {
  double accel = 1.0, gyro = 1.0, mag_mgauss = 1.0;
};

Factors factors(const io::ImuLog& log) {
  Factors k;
  auto refuse = [&](const char* sensor) {
    throw InputError(fmt::format(
        "{}: the {} readings' units are not known or not physical: DataFlash holds m/s^2, rad/s "
        "and milligauss",
        log.source, sensor));
  };
  if (log.has_accel()) {
    if (!log.accel_units || *log.accel_units == AccelUnits::kCounts) refuse("accelerometer");
    k.accel = accel_factor(*log.accel_units, AccelUnits::kMetersPerSecond2);
  }
  if (log.has_gyro()) {
    if (!log.gyro_units || *log.gyro_units == GyroUnits::kCounts) refuse("gyroscope");
    k.gyro = gyro_factor(*log.gyro_units, GyroUnits::kRadPerSecond);
  }
  if (log.has_mag()) {
    const auto u = log.mag_units.value_or(MagUnits::kArbitrary);
    k.mag_mgauss = u == MagUnits::kGauss        ? 1e3
                   : u == MagUnits::kMicroTesla ? 10.0
                   : u == MagUnits::kNanoTesla  ? 0.01
                                                : 0.0;
    if (k.mag_mgauss == 0.0) refuse("magnetometer");
  }
  return k;
}

std::int16_t mgauss(double v, const io::ImuLog& log) {
  const double r = std::round(v);
  if (!(std::fabs(r) <= 32767))
    throw InputError(fmt::format("{}: a magnetometer reading of {} mGauss leaves DataFlash's int16",
                                 log.source, v));
  return static_cast<std::int16_t>(r);
}

// One IMU sample as IMU, or as an ACC and a GYR message.
void imu_sample(std::string& out, const io::ImuLog& log, std::size_t i, std::uint64_t t_us,
                const Factors& k, const DataflashWriteOptions& o) {
  const Eigen::Vector3d a =
      log.has_accel() ? Eigen::Vector3d(log.accel_raw[i] * k.accel) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d w =
      log.has_gyro() ? Eigen::Vector3d(log.gyro_raw[i] * k.gyro) : Eigen::Vector3d::Zero();
  const auto inst = static_cast<std::uint8_t>(o.instance);
  if (o.batch) {
    for (const bool acc : {true, false}) {
      Message m(acc ? kAcc : kGyr);
      m.put<std::uint64_t>(t_us);
      if (!o.legacy) m.put<std::uint8_t>(inst);
      m.put<std::uint64_t>(t_us);
      for (int c = 0; c < 3; ++c) m.put<float>(static_cast<float>(acc ? a[c] : w[c]));
      out += m.bytes();
    }
    return;
  }
  const float temp =
      log.has_temp() ? static_cast<float>(log.temp_c[i]) : std::numeric_limits<float>::quiet_NaN();
  Message m(kImu);
  if (o.legacy)
    m.put<std::uint32_t>(static_cast<std::uint32_t>(t_us / 1000));
  else
    m.put<std::uint64_t>(t_us).put<std::uint8_t>(inst);
  for (int c = 0; c < 3; ++c) m.put<float>(static_cast<float>(w[c]));
  for (int c = 0; c < 3; ++c) m.put<float>(static_cast<float>(a[c]));
  m.put<std::uint32_t>(0).put<std::uint32_t>(0).put<float>(temp);
  if (!o.legacy)
    m.put<std::uint8_t>(1).put<std::uint8_t>(1).put<std::uint16_t>(0).put<std::uint16_t>(0);
  out += m.bytes();
}

void mag_sample(std::string& out, const io::ImuLog& log, std::size_t i, std::uint64_t t_us,
                const Factors& k, const DataflashWriteOptions& o) {
  Message m(kMag);
  if (o.legacy)
    m.put<std::uint32_t>(static_cast<std::uint32_t>(t_us / 1000));
  else
    m.put<std::uint64_t>(t_us).put<std::uint8_t>(static_cast<std::uint8_t>(o.instance));
  for (int c = 0; c < 3; ++c) m.put<std::int16_t>(mgauss(log.mag_raw[i][c] * k.mag_mgauss, log));
  for (int c = 0; c < 6; ++c) m.put<std::int16_t>(0);
  if (!o.legacy) m.put<std::uint8_t>(1).put<std::uint32_t>(static_cast<std::uint32_t>(t_us / 1000));
  out += m.bytes();
}

std::uint64_t micros(double t_s, const DataflashWriteOptions& o) {
  return o.start_us + static_cast<std::uint64_t>(std::llround(t_s * 1e6));
}

}  // namespace

bool is_dataflash_name(const std::string& path) {
  const auto dot = path.rfind('.');
  if (dot == std::string::npos) return false;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == "bin";
}

std::string dataflash_bytes(const io::ImuLog& log, const DataflashWriteOptions& o) {
  if (o.instance < 0 || o.instance > 2)
    throw InputError(fmt::format("DataFlash instance {}: ArduPilot logs 0..2", o.instance));
  const Factors k = factors(log);
  const Layouts l = layouts(o);
  std::string out;
  out.reserve(200 + log.size() * (o.batch ? 76 : 54) + log.mag_raw.size() * 35);
  fmt_message(out, kFmt, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns");
  const auto define = [&](std::uint8_t type, const Layout& x) {
    fmt_message(out, type, x.name, x.format, x.labels);
  };
  define(kParm, l.parm);
  if (o.batch) {
    define(kAcc, l.acc);
    define(kGyr, l.gyr);
  } else {
    define(kImu, l.imu);
  }
  define(kMag, l.mag);
  if (!o.legacy) units(out, l, o.batch);
  for (const auto& [name, value] : o.parameters) {
    Message m(kParm);
    if (!o.legacy) m.put<std::uint64_t>(o.start_us);
    m.chars(name, 16).put<float>(static_cast<float>(value));
    if (!o.legacy) m.put<float>(static_cast<float>(value));
    out += m.bytes();
  }
  // The samples in time order, the magnetometer's merged in by its own times.
  std::size_t i = 0, j = 0;
  while (i < log.size() || j < log.mag_raw.size()) {
    const bool imu = j >= log.mag_raw.size() || (i < log.size() && log.t_s[i] <= log.mag_t_s[j]);
    if (imu) {
      imu_sample(out, log, i, micros(log.t_s[i], o), k, o);
      ++i;
    } else {
      mag_sample(out, log, j, micros(log.mag_t_s[j], o), k, o);
      ++j;
    }
  }
  return out;
}

void write_log_dataflash(const io::ImuLog& log, const std::string& path,
                         const DataflashWriteOptions& options) {
  io::write_file_atomic(path, dataflash_bytes(log, options));
}

}  // namespace plumb::sim
