#pragma once
// An autopilot log's IMU samples as rows, in bounded memory: the messages are chosen from a
// first pass that counts them (as the log's reader chooses), then read in a second as they
// come. One class for ULog and DataFlash; `Format` names the log's types and its few words:
//   Contents, Stream (next(imu, mag) -> Got::kImu/kMag/kEnd, reader()), ImuSample, MagSample;
//   count(path), choose(contents, options, path), has_imu(choice), accel(choice),
//   gyro(choice), the messages `kNoSamples` ("{path}: ... {message} ...") and `kMessage`
//   (what one message is called), and left_out(reader) (what the reader skipped, or "").

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "plumb/core/error.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/row_source.hpp"

namespace plumb::io {

template <class Format>
class AutopilotRows : public RowSource {
 public:
  AutopilotRows(const std::string& path, const ReadOptions& options)
      : path_(path),
        contents_(Format::count(path)),
        stream_(path, Format::choose(contents_, options, path)) {
    const auto& ch = stream_.choice();
    if (!Format::has_imu(ch))
      throw InputError(fmt::format("{}: no IMU messages to read rows from", path));
    have_first_ = read_imu(first_);
    if (!have_first_)
      throw InputError(fmt::format(fmt::runtime(Format::kNoSamples), path, ch.imu_source.message));
    temp_ = std::isfinite(first_.temp_c);
    layout_.delimiter = ',';
    layout_.has_header = true;
    layout_.names = {"t"};
    layout_.roles = {Role::kTime};
    if (Format::accel(ch))
      for (Role r : {Role::kAx, Role::kAy, Role::kAz}) add(r, "m/s^2");
    if (Format::gyro(ch))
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
    typename Format::ImuSample s;
    for (;;) {
      if (have_first_) {
        s = first_;
        have_first_ = false;
      } else if (!read_imu(s)) {
        finish();
        return false;
      }
      if (started_ && s.t_us <= last_us_) {
        skip(fmt::format("{}: {} {}: its sample time {} us is not after the previous sample's",
                         path_, Format::kMessage, s.index + 1, s.t_us));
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
  using Stream = typename Format::Stream;

  void add(Role r, const char* unit) {
    layout_.names.emplace_back(role_name(r));
    layout_.roles.push_back(r);
    layout_.unit_hints[static_cast<int>(r)] = unit;
  }
  bool read_imu(typename Format::ImuSample& s) {
    typename Format::MagSample m;
    for (;;) {
      const auto got = stream_.next(s, m);
      if (got == Stream::Got::kEnd) return false;
      if (got == Stream::Got::kImu) return true;
    }
  }
  // What was left out, and where a damaged file stopped, as the skip count's first message.
  void finish() {
    if (finished_) return;
    finished_ = true;
    const std::string left_out = Format::left_out(stream_.reader());
    if (!left_out.empty()) skip(left_out);
    if (!stream_.reader().damage().empty()) skip(stream_.reader().damage());
  }
  void skip(const std::string& why) {
    if (skipped_++ == 0) first_skip_ = why;
  }

  std::string path_;
  typename Format::Contents contents_;
  Stream stream_;
  Layout layout_;
  typename Format::ImuSample first_;
  bool have_first_ = false, temp_ = false, started_ = false, finished_ = false;
  std::uint64_t origin_us_ = 0, last_us_ = 0, skipped_ = 0;
  std::string first_skip_;
};

}  // namespace plumb::io
