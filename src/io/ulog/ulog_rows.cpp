// A ULog's IMU samples as rows, in bounded memory (io/autopilot_rows.hpp).

#include "io/autopilot_rows.hpp"
#include "io/ulog/ulog_samples.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::io {
namespace {

struct UlogRowsTraits {
  using Contents = UlogContents;
  using Stream = ulog::SampleStream;
  using ImuSample = ulog::ImuSample;
  using MagSample = ulog::MagSample;
  static constexpr const char* kNoSamples = "{}: the {} topic holds no messages";
  static constexpr const char* kMessage = "data message";
  static Contents count(const std::string& path) { return ulog::count_topics(path); }
  static ulog::Choice choose(const Contents& c, const ReadOptions& o, const std::string& path) {
    return ulog::choose(c, o, path);
  }
  static bool has_imu(const ulog::Choice& ch) { return ch.imu != ulog::ImuKind::kNone; }
  static bool accel(const ulog::Choice& ch) {
    return ch.imu != ulog::ImuKind::kRaw || ch.raw_accel;
  }
  static bool gyro(const ulog::Choice& ch) { return ch.imu != ulog::ImuKind::kRaw || ch.raw_gyro; }
  template <class Reader>
  static std::string left_out(const Reader&) {
    return {};
  }
};

}  // namespace

std::unique_ptr<RowSource> open_ulog_rows(const std::string& path, const ReadOptions& options) {
  require_valid(options, "read options");
  return std::make_unique<AutopilotRows<UlogRowsTraits>>(path, options);
}

}  // namespace plumb::io
