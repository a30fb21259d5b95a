#include "plumb/io/row_source.hpp"

#include <fmt/format.h>

#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::io {
namespace {

// One text log.
class TextRows : public RowSource {
 public:
  TextRows(const std::string& path, const ReadOptions& o) : reader_(path, o) {}
  [[nodiscard]] const Layout& layout() const override { return reader_.layout(); }
  [[nodiscard]] const std::string& source() const override { return reader_.path(); }
  [[nodiscard]] const std::string& path() const override { return reader_.path(); }
  bool next(Row& row) override { return reader_.next(row); }
  [[nodiscard]] std::uint64_t bytes_read() const override { return reader_.bytes_read(); }
  [[nodiscard]] std::uint64_t total_bytes() const override { return reader_.file_size(); }
  [[nodiscard]] std::uint64_t skipped_rows() const override { return reader_.skipped_rows(); }
  [[nodiscard]] const std::string& first_skip_message() const override {
    return reader_.first_skip_message();
  }

 private:
  LogReader reader_;
};

// The rows of one log, or of an accelerometer and a gyroscope file read in step (one file per
// sensor, as imu_tk writes them: the same samples, row by row, with the same timestamps).
class PairedRows : public RowSource {
 public:
  PairedRows(const SplitPaths& p, const ReadOptions& o) {
    if (!p.mag.empty())
      throw InputError(fmt::format(
          "{}: rows are read in step from an accelerometer and a gyroscope file only", p.mag));
    if (p.accel.empty() && p.gyro.empty()) throw InputError("no log given");
    if (!p.accel.empty()) a_ = open_sensor_file(p.accel, o, SensorFile::kAccel);
    if (!p.gyro.empty()) {
      auto g = open_sensor_file(p.gyro, o, SensorFile::kGyro);
      if (a_)
        g_ = std::move(g);
      else
        a_ = std::move(g);
    }
    layout_ = a_->layout();
    source_ = a_->path();
    for (auto& d : layout_.decisions) d = a_->path() + ": " + d;
    if (!g_) return;
    source_ += " + " + g_->path();
    const Layout& gl = g_->layout();
    for (std::size_t i = 0; i < gl.roles.size(); ++i) {
      const Role r = gl.roles[i];
      if (r < Role::kGx || r > Role::kGz) continue;
      layout_.names.push_back(gl.names[i]);
      layout_.roles.push_back(r);
      layout_.text_columns.push_back(false);
      layout_.unit_hints[static_cast<int>(r)] = gl.unit_hints[static_cast<int>(r)];
    }
    for (const auto& d : gl.decisions) layout_.decisions.push_back(g_->path() + ": " + d);
    if (gl.has(Role::kTime) && gl.time_units) g_seconds_ = seconds_per(*gl.time_units);
    if (layout_.has(Role::kTime) && layout_.time_units)
      a_seconds_ = seconds_per(*layout_.time_units);
  }

  [[nodiscard]] const Layout& layout() const override { return layout_; }
  [[nodiscard]] const std::string& source() const override { return source_; }
  [[nodiscard]] const std::string& path() const override { return a_->path(); }

  bool next(Row& row) override {
    const bool more = a_->next(row);
    if (!g_) return more;
    const bool more_g = g_->next(grow_);
    if (more != more_g)
      throw InputError(fmt::format(
          "{}: ends at line {} while {} goes on; accelerometer and gyroscope files must hold "
          "the same samples",
          more ? g_->path() : a_->path(), more ? grow_.line : row.line,
          more ? a_->path() : g_->path()));
    if (!more) return false;
    constexpr int t = static_cast<int>(Role::kTime);
    if (layout_.has(Role::kTime) && g_->layout().has(Role::kTime)) {
      const double ta = row.value[t] * a_seconds_, tg = grow_.value[t] * g_seconds_;
      if (std::abs(ta - tg) > 1e-6 * std::max(1.0, std::abs(ta)))
        throw InputError(fmt::format(
            "{}:{}: timestamp {:.9g} s differs from {}:{}'s {:.9g} s; accelerometer and "
            "gyroscope files must share timestamps",
            g_->path(), grow_.line, tg, a_->path(), row.line, ta));
    }
    for (int k = static_cast<int>(Role::kGx); k <= static_cast<int>(Role::kGz); ++k)
      row.value[k] = grow_.value[k];
    return true;
  }

  [[nodiscard]] std::uint64_t bytes_read() const override {
    return a_->bytes_read() + (g_ ? g_->bytes_read() : 0);
  }
  [[nodiscard]] std::uint64_t total_bytes() const override {
    return a_->file_size() + (g_ ? g_->file_size() : 0);
  }
  [[nodiscard]] std::uint64_t skipped_rows() const override {
    return a_->skipped_rows() + (g_ ? g_->skipped_rows() : 0);
  }
  [[nodiscard]] const std::string& first_skip_message() const override {
    return a_->skipped_rows() > 0 || !g_ ? a_->first_skip_message() : g_->first_skip_message();
  }

 private:
  std::unique_ptr<LogReader> a_, g_;
  Layout layout_;
  Row grow_;
  std::string source_;
  double a_seconds_ = 1.0, g_seconds_ = 1.0;
};

}  // namespace

std::unique_ptr<RowSource> open_rows(const std::string& path, const ReadOptions& options) {
  if (is_ulog(path)) return open_ulog_rows(path, options);
  if (is_dataflash(path)) return open_dataflash_rows(path, options);
  if (is_bag(path)) return open_bag_rows(path, options);
  return std::make_unique<TextRows>(path, options);
}

std::unique_ptr<RowSource> open_rows(const SplitPaths& paths, const ReadOptions& options) {
  return std::make_unique<PairedRows>(paths, options);
}

}  // namespace plumb::io
