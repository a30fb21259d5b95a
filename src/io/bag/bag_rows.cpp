// A bag's IMU samples as rows, in bounded memory: the first samples are held back to decide
// the clock and the units (as read_bag decides them on the whole file), then the rest are
// handed out as they are read.

#include <fmt/format.h>

#include <deque>

#include "io/bag/bag_sample.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/bag.hpp"

namespace plumb::io {
namespace {

using bag::MsgType;
using bag::Sample;

// Samples looked at before the first row goes out.
constexpr std::size_t kLookahead = 400;

class BagRows : public RowSource {
 public:
  BagRows(const std::string& path, const ReadOptions& options)
      : path_(path), reader_(path, options) {
    if (reader_.selection().imu.empty())
      throw InputError(fmt::format("{}: no sensor_msgs/Imu topic to read rows from", path));
    fill_lookahead(options);
    layout_.delimiter = ',';
    layout_.has_header = true;
    layout_.names = {"t", "ax", "ay", "az", "gx", "gy", "gz"};
    layout_.roles = {Role::kTime, Role::kAx, Role::kAy, Role::kAz, Role::kGx, Role::kGy, Role::kGz};
    layout_.text_columns.assign(7, false);
    layout_.time_units = TimeUnits::kSeconds;
    if (!units_.accel_counts)
      for (Role r : {Role::kAx, Role::kAy, Role::kAz})
        layout_.unit_hints[static_cast<int>(r)] = "m/s^2";
    if (!units_.gyro_counts)
      for (Role r : {Role::kGx, Role::kGy, Role::kGz})
        layout_.unit_hints[static_cast<int>(r)] = "rad/s";
    layout_.first_data_line = 1;
  }

  [[nodiscard]] const Layout& layout() const override { return layout_; }
  [[nodiscard]] const std::string& source() const override { return path_; }
  [[nodiscard]] const std::string& path() const override { return path_; }

  bool next(Row& row) override {
    Sample s;
    for (;;) {
      if (!pending_.empty()) {
        s = pending_.front();
        pending_.pop_front();
      } else if (!next_imu(s)) {
        if (!reader_.damage().empty() && !damage_noted_) {
          damage_noted_ = true;
          skip(reader_.damage());
        }
        return false;
      }
      const std::int64_t t = header_ ? s.value.stamp_ns : s.receive_ns;
      if (started_ && t <= last_ns_) {
        skip(fmt::format("{}: message {}: its time {} ns is not after the previous sample's", path_,
                         s.index + 1, t));
        continue;
      }
      if (!started_) origin_ns_ = t;
      started_ = true;
      last_ns_ = t;
      row.line = s.index + 1;
      row.fields.clear();
      row.value.fill(std::numeric_limits<double>::quiet_NaN());
      row.value[static_cast<int>(Role::kTime)] = static_cast<double>(t - origin_ns_) / 1e9;
      for (int k = 0; k < 3; ++k) {
        row.value[static_cast<int>(Role::kAx) + k] = s.value.a[k];
        row.value[static_cast<int>(Role::kGx) + k] = s.value.w[k];
      }
      return true;
    }
  }

  [[nodiscard]] std::uint64_t bytes_read() const override { return reader_.bytes_read(); }
  [[nodiscard]] std::uint64_t total_bytes() const override { return reader_.total_bytes(); }
  [[nodiscard]] std::uint64_t skipped_rows() const override { return skipped_; }
  [[nodiscard]] const std::string& first_skip_message() const override { return first_skip_; }

 private:
  bool next_imu(Sample& s) {
    while (reader_.next(s))
      if (s.role == MsgType::kImu) return true;
    return false;
  }
  void skip(const std::string& why) {
    if (skipped_++ == 0) first_skip_ = why;
  }
  void fill_lookahead(const ReadOptions& options) {
    Sample s;
    while (pending_.size() < kLookahead && next_imu(s)) pending_.push_back(s);
    if (pending_.empty())
      throw InputError(
          fmt::format("{}: topic '{}' holds no messages", path_, reader_.selection().imu));
    bag::Series head;
    for (const auto& h : pending_) head.push(h);
    std::vector<std::string> notes;
    std::uint64_t dropped = 0;
    const auto t =
        bag::choose_times(head, options.bag_time, reader_.selection().imu, notes, dropped);
    // The clock choose_times took on the first samples: header stamps unless it noted why not.
    header_ = options.bag_time == BagTime::kHeader && notes.empty();
    units_ = bag::detect_units(head.a, head.w, {}, notes);
    layout_.decisions.push_back(reader_.describe());
    for (const auto& d : reader_.selection().decisions) layout_.decisions.push_back(d);
    for (const auto& n : notes) layout_.decisions.push_back(n);
    for (const auto& n : reader_.notes()) layout_.decisions.push_back(n);
  }

  std::string path_;
  bag::SampleReader reader_;
  std::deque<Sample> pending_;
  Layout layout_;
  bag::Units units_;
  bool header_ = true, started_ = false, damage_noted_ = false;
  std::int64_t origin_ns_ = 0, last_ns_ = 0;
  std::uint64_t skipped_ = 0;
  std::string first_skip_;
};

}  // namespace

std::unique_ptr<RowSource> open_bag_rows(const std::string& path, const ReadOptions& options) {
  require_valid(options, "read options");
  return std::make_unique<BagRows>(path, options);
}

}  // namespace plumb::io
