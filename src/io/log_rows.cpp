#include "plumb/io/log_rows.hpp"

#include <string>

namespace plumb::io {
namespace {

class MemoryRows : public RowSource {
 public:
  explicit MemoryRows(const ImuLog& log) : log_(log) {
    add(Role::kTime, "t", "");
    if (log.has_accel()) {
      const std::string hint = log.accel_units ? std::string(to_string(*log.accel_units)) : "";
      add(Role::kAx, "ax", hint);
      add(Role::kAy, "ay", hint);
      add(Role::kAz, "az", hint);
    }
    if (log.has_gyro()) {
      const std::string hint = log.gyro_units ? std::string(to_string(*log.gyro_units)) : "";
      add(Role::kGx, "gx", hint);
      add(Role::kGy, "gy", hint);
      add(Role::kGz, "gz", hint);
    }
    if (log.has_temp()) add(Role::kTemp, "temp", "");
    layout_.has_header = true;
    layout_.time_units = TimeUnits::kSeconds;
    layout_.first_data_line = 1;
    total_bytes_ = log.size() * sizeof(double) * layout_.roles.size();
  }

  [[nodiscard]] const Layout& layout() const override { return layout_; }
  [[nodiscard]] const std::string& source() const override { return log_.source; }
  [[nodiscard]] const std::string& path() const override { return log_.source; }
  bool next(Row& row) override {
    if (next_ >= log_.size()) return false;
    const std::size_t i = next_++;
    row.line = i + 1;
    row.fields.clear();  // no text: every value is in row.value
    row.value.fill(std::numeric_limits<double>::quiet_NaN());
    auto set = [&row](Role r, double v) { row.value[static_cast<int>(r)] = v; };
    set(Role::kTime, log_.t_s[i]);
    if (log_.has_accel())
      for (int k = 0; k < 3; ++k)
        set(static_cast<Role>(static_cast<int>(Role::kAx) + k), log_.accel_raw[i][k]);
    if (log_.has_gyro())
      for (int k = 0; k < 3; ++k)
        set(static_cast<Role>(static_cast<int>(Role::kGx) + k), log_.gyro_raw[i][k]);
    if (log_.has_temp()) set(Role::kTemp, log_.temp_c[i]);
    return true;
  }
  [[nodiscard]] std::uint64_t bytes_read() const override {
    return log_.size() == 0 ? total_bytes_ : total_bytes_ * next_ / log_.size();
  }
  [[nodiscard]] std::uint64_t total_bytes() const override { return total_bytes_; }
  [[nodiscard]] std::uint64_t skipped_rows() const override { return 0; }
  [[nodiscard]] const std::string& first_skip_message() const override { return no_skip_; }

 private:
  void add(Role r, const char* name, const std::string& unit_hint) {
    layout_.names.emplace_back(name);
    layout_.roles.push_back(r);
    layout_.text_columns.push_back(false);
    layout_.unit_hints[static_cast<int>(r)] = unit_hint;
  }

  const ImuLog& log_;
  Layout layout_;
  std::size_t next_ = 0;
  std::uint64_t total_bytes_ = 0;
  std::string no_skip_;
};

}  // namespace

std::unique_ptr<RowSource> rows_of(const ImuLog& log) { return std::make_unique<MemoryRows>(log); }

}  // namespace plumb::io
