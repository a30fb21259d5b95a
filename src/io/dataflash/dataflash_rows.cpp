// A DataFlash log's IMU samples as rows, in bounded memory: the messages are chosen from a
// first pass that counts them (as read_dataflash chooses), then read in a second as they come.

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "io/dataflash/dataflash_samples.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/dataflash.hpp"

namespace plumb::io {
namespace {

class DataflashRows : public RowSource {
 public:
  DataflashRows(const std::string& path, const ReadOptions& options)
      : path_(path),
        contents_(dataflash::count_topics(path)),
        stream_(path, dataflash::choose(contents_, options, path)) {
    const dataflash::Choice& ch = stream_.choice();
    if (ch.imu == dataflash::ImuKind::kNone)
      throw InputError(fmt::format("{}: no IMU messages to read rows from", path));
    have_first_ = read_imu(first_);
    if (!have_first_)
      throw InputError(
          fmt::format("{}: the {} messages hold no samples", path, ch.imu_source.message));
    const bool accel = ch.imu != dataflash::ImuKind::kPair || ch.acc;
    const bool gyro = ch.imu != dataflash::ImuKind::kPair || ch.gyr;
    temp_ = std::isfinite(first_.temp_c);
    layout_.delimiter = ',';
    layout_.has_header = true;
    layout_.names = {"t"};
    layout_.roles = {Role::kTime};
    if (accel)
      for (Role r : {Role::kAx, Role::kAy, Role::kAz}) add(r, "m/s^2");
    if (gyro)
      for (Role r : {Role::kGx, Role::kGy, Role::kGz}) add(r, "rad/s");
    if (temp_) add(Role::kTemp, "");
    layout_.text_columns.assign(layout_.names.size(), false);
    layout_.time_units = TimeUnits::kSeconds;
    layout_.first_data_line = 1;
    layout_.decisions.push_back(fmt::format("{}: {}", path, contents_.format));
    for (const auto& d : ch.decisions) layout_.decisions.push_back(d);
  }

  [[nodiscard]] const Layout& layout() const override { return layout_; }
  [[nodiscard]] const std::string& source() const override { return path_; }
  [[nodiscard]] const std::string& path() const override { return path_; }

  bool next(Row& row) override {
    dataflash::ImuSample s;
    for (;;) {
      if (have_first_) {
        s = first_;
        have_first_ = false;
      } else if (!read_imu(s)) {
        finish();
        return false;
      }
      if (started_ && s.t_us <= last_us_) {
        skip(
            fmt::format("{}: message {}: its sample time {} us is not after the previous "
                        "sample's",
                        path_, s.index + 1, s.t_us));
        continue;
      }
      if (!started_) origin_us_ = s.t_us;
      started_ = true;
      last_us_ = s.t_us;
      row.line = s.index + 1;
      row.fields.clear();
      row.value.fill(std::numeric_limits<double>::quiet_NaN());
      row.value[static_cast<int>(Role::kTime)] = static_cast<double>(s.t_us - origin_us_) * 1e-6;
      for (int k = 0; k < 3; ++k) {
        row.value[static_cast<int>(Role::kAx) + k] = s.a[k];
        row.value[static_cast<int>(Role::kGx) + k] = s.w[k];
      }
      if (temp_) row.value[static_cast<int>(Role::kTemp)] = s.temp_c;
      return true;
    }
  }

  [[nodiscard]] std::uint64_t bytes_read() const override { return stream_.reader().bytes_read(); }
  [[nodiscard]] std::uint64_t total_bytes() const override {
    return stream_.reader().total_bytes();
  }
  [[nodiscard]] std::uint64_t skipped_rows() const override { return skipped_; }
  [[nodiscard]] const std::string& first_skip_message() const override { return first_skip_; }

 private:
  void add(Role r, const char* unit) {
    layout_.names.emplace_back(role_name(r));
    layout_.roles.push_back(r);
    layout_.unit_hints[static_cast<int>(r)] = unit;
  }
  bool read_imu(dataflash::ImuSample& s) {
    dataflash::MagSample m;
    for (;;) {
      const auto got = stream_.next(s, m);
      if (got == dataflash::SampleStream::Got::kEnd) return false;
      if (got == dataflash::SampleStream::Got::kImu) return true;
    }
  }
  // What was left out, and where a damaged file stopped, as the skip count's first message.
  void finish() {
    if (finished_) return;
    finished_ = true;
    if (!stream_.reader().skipped_summary().empty()) skip(stream_.reader().skipped_summary());
    if (!stream_.reader().damage().empty()) skip(stream_.reader().damage());
  }
  void skip(const std::string& why) {
    if (skipped_++ == 0) first_skip_ = why;
  }

  std::string path_;
  DataflashContents contents_;
  dataflash::SampleStream stream_;
  Layout layout_;
  dataflash::ImuSample first_;
  bool have_first_ = false, temp_ = false, started_ = false, finished_ = false;
  std::uint64_t origin_us_ = 0, last_us_ = 0, skipped_ = 0;
  std::string first_skip_;
};

}  // namespace

std::unique_ptr<RowSource> open_dataflash_rows(const std::string& path,
                                               const ReadOptions& options) {
  require_valid(options, "read options");
  return std::make_unique<DataflashRows>(path, options);
}

}  // namespace plumb::io
