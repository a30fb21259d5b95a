// A DataFlash log's IMU samples as rows, in bounded memory (io/autopilot_rows.hpp).

#include "io/autopilot_rows.hpp"
#include "io/dataflash/dataflash_samples.hpp"
#include "plumb/io/dataflash.hpp"

namespace plumb::io {
namespace {

struct DataflashRowsTraits {
  using Contents = DataflashContents;
  using Stream = dataflash::SampleStream;
  using ImuSample = dataflash::ImuSample;
  using MagSample = dataflash::MagSample;
  static constexpr const char* kNoSamples = "{}: the {} messages hold no samples";
  static constexpr const char* kMessage = "message";
  static Contents count(const std::string& path) { return dataflash::count_topics(path); }
  static dataflash::Choice choose(const Contents& c, const ReadOptions& o,
                                  const std::string& path) {
    return dataflash::choose(c, o, path);
  }
  static bool has_imu(const dataflash::Choice& ch) { return ch.imu != dataflash::ImuKind::kNone; }
  static bool accel(const dataflash::Choice& ch) {
    return ch.imu != dataflash::ImuKind::kPair || ch.acc;
  }
  static bool gyro(const dataflash::Choice& ch) {
    return ch.imu != dataflash::ImuKind::kPair || ch.gyr;
  }
  // Messages of a type with no FMT, and garbage skipped to the next header.
  template <class Reader>
  static std::string left_out(const Reader& r) {
    return r.skipped_summary();
  }
};

}  // namespace

std::unique_ptr<RowSource> open_dataflash_rows(const std::string& path,
                                               const ReadOptions& options) {
  require_valid(options, "read options");
  return std::make_unique<AutopilotRows<DataflashRowsTraits>>(path, options);
}

}  // namespace plumb::io
