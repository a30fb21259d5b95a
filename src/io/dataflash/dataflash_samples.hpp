#pragma once
// A DataFlash log's IMU and magnetometer samples (internal): which sensor message each format
// is and its fields, which messages to read (chosen from a first pass's counts or as the
// options name them), then their samples in file order, ACC and GYR of one instance paired by
// sample time.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/imu_pairer.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/dataflash_reader.hpp"
#include "plumb/io/log_reader.hpp"

namespace plumb::io::dataflash {

enum class Role { kOther, kImu, kAcc, kGyr, kMag };

// What a format is and the fields a sample is made of.
struct Fields {
  const DataflashFormat* format = nullptr;
  Role role = Role::kOther;
  std::string base;       // "IMU" for IMU, IMU2 and IMU3; the name for other messages
  int name_instance = 0;  // from a numbered name (IMU2: 1, ACC1: 0)
  const DataflashField *inst = nullptr, *time_us = nullptr, *time_ms = nullptr,
                       *sample_us = nullptr, *temp = nullptr;
  std::array<const DataflashField*, 3> acc{}, gyr{}, mag{};

  [[nodiscard]] int instance(const DataflashMessage& m) const;
  // SampleUS where the message has it, else TimeUS, else TimeMS [us]; false when none.
  bool time(const DataflashMessage& m, std::uint64_t& us) const;
};

// The units FMTU states for a sensor format's fields ("GyrX rad/s, AccX m/s/s", "MagX Gauss x
// 0.001"; the temperature's too with `with_temp`); empty when it states none. Read at the end
// of a pass: ArduPilot writes the UNIT and MULT tables after the messages that use them begin.
std::string units_text(const DataflashFormat& format, Role role, bool with_temp);

// The fields of each format, made when its first message is seen.
class FieldCache {
 public:
  const Fields& of(const DataflashMessage& m);

 private:
  std::array<std::unique_ptr<Fields>, 256> by_type_;
};

// Every message type's count (list_dataflash without the time spans and temperatures): what
// choose() needs, in a quicker pass.
DataflashContents count_topics(const std::string& path);

enum class ImuKind { kNone, kImu, kPair };

struct Choice {
  ImuKind imu = ImuKind::kNone;
  int imu_instance = 0;
  bool acc = false, gyr = false;  // kPair: which of the two are read
  bool mag = false;
  int mag_instance = 0;
  AutopilotSource imu_source, mag_source;
  std::vector<std::string> decisions;
};

// The messages to read. Throws InputError naming the file when a named message is absent or
// there is nothing to read.
Choice choose(const DataflashContents& contents, const ReadOptions& options,
              const std::string& path);

struct ImuSample {
  std::uint64_t t_us = 0;                                                    // [us since boot]
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();  // [m/s^2], [rad/s]
  double temp_c = 0.0;      // NaN when the message has none
  std::uint64_t index = 0;  // 0-based message count of the file
};
struct MagSample {
  std::uint64_t t_us = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();  // [gauss]
};

// The chosen messages' samples in file order.
class SampleStream {
 public:
  SampleStream(const std::string& path, Choice choice);
  enum class Got { kEnd, kImu, kMag };
  Got next(ImuSample& imu, MagSample& mag);
  [[nodiscard]] const Choice& choice() const { return choice_; }
  [[nodiscard]] const DataflashReader& reader() const { return reader_; }
  // Notes on what was dropped (unpaired ACC/GYR samples, messages without a time) and the
  // units FMTU stated.
  [[nodiscard]] std::vector<std::string> notes() const;

 private:
  bool take(const DataflashMessage& m, const Fields& f, ImuSample& imu, MagSample& mag, Got& got);
  void note_units(const Fields& f) { read_.emplace_back(f.format, f.role); }

  DataflashReader reader_;
  Choice choice_;
  FieldCache cache_;
  ImuPairer<ImuSample> pairer_;  // ACC with GYR
  std::uint64_t untimed_ = 0;
  std::vector<std::pair<const DataflashFormat*, Role>> read_;  // formats read, once each
};

}  // namespace plumb::io::dataflash
