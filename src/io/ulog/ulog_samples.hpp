#pragma once
// A ULog's IMU and magnetometer samples (internal): which messages to read (chosen from a
// first pass's counts or as the options name them), then their samples in file order, the
// raw accelerometer and gyroscope of one instance paired by sample time.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/imu_pairer.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/ulog.hpp"
#include "plumb/io/ulog_reader.hpp"

namespace plumb::io::ulog {

/// Where the accelerometer and gyroscope come from.
enum class ImuKind { kNone, kRaw, kCombined, kVehicleImu };

struct Choice {
  ImuKind imu = ImuKind::kNone;
  int imu_instance = 0;
  bool raw_accel = false, raw_gyro = false;  ///< kRaw: which of the two are read
  bool mag = false, mag_raw = false;
  int mag_instance = 0;
  AutopilotSource imu_source, mag_source;
  std::vector<std::string> decisions;
};

/// Every subscription's message count and device id (list_ulog without the time spans and
/// temperatures): what choose() needs, in a quicker pass.
UlogContents count_topics(const std::string& path);

/// The messages to read, from `contents` (list_ulog) and the topics `options` names. Throws
/// InputError naming the file when a named topic is absent or there is nothing to read.
Choice choose(const UlogContents& contents, const ReadOptions& options, const std::string& path);

struct ImuSample {
  std::uint64_t t_us = 0;  ///< sample time [us since boot]
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  double temp_c = 0.0;      ///< NaN when the message has none
  std::uint64_t index = 0;  ///< 0-based data message count of the file, for messages
};
struct MagSample {
  std::uint64_t t_us = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();  ///< [gauss]
};

/// The chosen messages' samples in file order.
class SampleStream {
 public:
  SampleStream(const std::string& path, Choice choice);
  ~SampleStream();
  enum class Got { kEnd, kImu, kMag };
  Got next(ImuSample& imu, MagSample& mag);
  [[nodiscard]] const Choice& choice() const { return choice_; }
  [[nodiscard]] const UlogReader& reader() const { return reader_; }
  /// Notes on what was dropped (unpaired raw samples, invalid accelerometer stamps).
  [[nodiscard]] std::vector<std::string> notes() const;

 private:
  struct Fields;
  const Fields* fields_of(const UlogData& d);
  bool take(const UlogData& d, const Fields& f, ImuSample& imu, MagSample& mag, Got& got);

  UlogReader reader_;
  Choice choice_;
  std::vector<std::unique_ptr<Fields>> fields_;  // by msg_id, made when first seen
  ImuPairer<ImuSample> pairer_;                  // sensor_accel with sensor_gyro
  std::uint64_t invalid_accel_ = 0;
};

}  // namespace plumb::io::ulog
