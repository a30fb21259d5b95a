#pragma once
/// @file
/// Streaming reader of text logs: CSV or whitespace-separated, with or without a header row,
/// with optional preamble lines (`Fs,100`) before the header, LF or CRLF, with or without a
/// UTF-8 byte-order mark. It decides the layout from the first lines, then hands out one row
/// at a time, so a multi-gigabyte log is read in constant memory.
///
/// Column roles come from the header names (`t`, `time`, `timestamp_us`, `ax`, `acc_x`,
/// `AccX`, `gyr_x`, `mag_x`, `temp`, ...), from the column count of a headerless file, or from
/// an explicit list (`--columns t,ax,ay,az,gx,gy,gz`). Every decision taken is recorded in
/// `Layout::decisions` so the tool can print it.

#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::io {

/// What a column holds.
enum class Role : int {
  kTime = 0,
  kAx,
  kAy,
  kAz,
  kGx,
  kGy,
  kGz,
  kMx,
  kMy,
  kMz,
  kTemp,
  kNone,  ///< kept as it is (an index, a label, an unknown column)
};
inline constexpr int kNumRoles = static_cast<int>(Role::kNone);

/// The short name of a role as used by `--columns` ("t", "ax", ..., "temp", "-").
std::string_view role_name(Role r);
/// Parse a column role ("t", "ax", ..., "temp"); "-", "_" and "skip" mean Role::kNone.
std::optional<Role> parse_role(std::string_view s);
/// Parse a comma-separated list of roles in file order ("t,ax,ay,az,-,gx,gy,gz"); throws
/// InputError naming the first entry that is not a role.
std::vector<Role> parse_columns(std::string_view list);
/// Guess the role from a header name, with the unit the name carries if any
/// ("time_ms" -> kTime and "ms"; "ax_g" -> kAx and "g").
struct HeaderGuess {
  Role role = Role::kNone;
  std::string unit;  ///< unit suffix found in the name, lower case; empty if none
};
HeaderGuess guess_role(std::string_view header_name);

/// Which clock a bag's samples are timed by.
enum class BagTime {
  kHeader,   ///< the message's header stamp (the driver's time of measurement)
  kReceive,  ///< the recorder's receive time (ROS 1 record time, MCAP log_time)
};

/// How to read a log; every field has a default that auto-detects.
struct ReadOptions {
  /// Explicit column roles in file order; empty: from the header or column count.
  std::vector<Role> columns;
  /// How Layout::decisions describes explicit `columns` (a per-sensor file's reader says
  /// which roles it gave them).
  std::string columns_decision = "columns as given";
  /// Time units of the time column; unset: from the header name, else from the sample spacing.
  std::optional<TimeUnits> time_units;
  /// Sampling rate [Hz] to synthesise timestamps when the log has none.
  std::optional<double> rate_hz;
  /// Turn malformed rows into a counted warning instead of an error.
  bool skip_bad_rows = false;
  /// Longest line accepted [bytes]; a longer one is an error (guards against binary input).
  std::size_t max_line_bytes = 1 << 20;
  /// Units of the raw readings, overriding the column names' hints; unset: from the names,
  /// else left for the calibrators to detect (ImuLog::accel_units and the like).
  std::optional<AccelUnits> accel_units;
  std::optional<GyroUnits> gyro_units;
  std::optional<MagUnits> mag_units;
  /// Bags (ROS 1, ROS 2, MCAP): the sensor_msgs/Imu topic; empty: the only one in the file.
  std::string topic;
  /// Bags: the sensor_msgs/MagneticField topic; empty: the only one, if there is one.
  std::string mag_topic;
  /// Bags: the sensor_msgs/Temperature topic, joined onto the IMU's times; empty: the only
  /// one, if there is one.
  std::string temp_topic;
  /// Bags: the clock of the samples; header stamps fall back to the receive time (with a
  /// note) when they are zero or do not increase.
  BagTime bag_time = BagTime::kHeader;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// The layout decided from the first lines of a file.
struct Layout {
  char delimiter = ',';  ///< ',', ';', '\t' or ' ' (any run of blanks)
  bool has_header = false;
  std::vector<std::string> names;          ///< column names (header, or synthesised "col1"...)
  std::vector<Role> roles;                 ///< one per column
  std::vector<bool> text_columns;          ///< columns that hold text in the data (labels)
  std::vector<std::string> preamble;       ///< lines before the header, as they are
  std::optional<double> preamble_rate_hz;  ///< a rate found in the preamble (`Fs,100`)
  std::optional<TimeUnits> time_units;     ///< decided time units when there is a time column
  std::array<std::string, kNumRoles> unit_hints;  ///< unit suffix of each role's header name
  std::vector<std::string> decisions;             ///< human-readable record of what was decided
  std::uint64_t first_data_line = 0;              ///< 1-based line number of the first data row
  bool columns_given = false;                     ///< the roles came from ReadOptions::columns

  /// Column index of a role, or -1.
  [[nodiscard]] int column_of(Role r) const;
  [[nodiscard]] bool has(Role r) const { return column_of(r) >= 0; }
};

/// One data row handed out by LogReader. The views stay valid until the next call.
struct Row {
  std::uint64_t line = 0;                 ///< 1-based line number in the file
  std::vector<std::string_view> fields;   ///< every field, trimmed
  std::array<double, kNumRoles> value{};  ///< parsed value of each role present (NaN if absent)
};

/// Streams the rows of one text log.
class LogReader {
 public:
  /// Opens `path` and decides the layout; throws InputError naming the file on failure.
  LogReader(std::string path, ReadOptions options);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  [[nodiscard]] const Layout& layout() const { return layout_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// Reads the columns as `roles` from now on, the layout decided again as if they had been
  /// given in ReadOptions::columns (with `decision` recorded): for a file whose columns are
  /// known only once its layout is seen (a per-sensor file). Before the first next() only.
  void use_columns(std::vector<Role> roles, std::string decision);

  /// Reads the next data row into `row`; false at the end of the file. A malformed row throws
  /// InputError (`file:line: column 'az': not a number: "1.2.3"`), or with skip_bad_rows is
  /// counted and skipped. Time is returned in the file's own units (see Layout::time_units).
  bool next(Row& row);

  /// Rows skipped as malformed so far (skip_bad_rows), and the first such message.
  [[nodiscard]] std::uint64_t skipped_rows() const { return skipped_; }
  [[nodiscard]] const std::string& first_skip_message() const { return first_skip_; }
  /// Bytes consumed so far and the file size, for progress display.
  [[nodiscard]] std::uint64_t bytes_read() const { return bytes_consumed_; }
  [[nodiscard]] std::uint64_t file_size() const { return file_size_; }
  /// Rows the file likely holds, from its size and the sampled lines' length (for reserve).
  [[nodiscard]] std::size_t estimated_rows() const { return estimated_rows_; }

 private:
  struct Line {
    std::uint64_t number;
    std::string text;
  };
  bool read_line(std::string_view& out, std::uint64_t& number);
  void detect_layout();
  // The phases of detect_layout, in order.
  std::vector<Line> sample_lines();
  std::size_t find_data(const std::vector<Line>& sample);
  void assign_roles();
  void decide_time_units(const std::vector<Line>& sample, std::size_t first_data);
  void decide_roles_and_time(const std::vector<Line>& sample, std::size_t first_data);
  bool parse_row(std::string_view text, std::uint64_t number, Row& row, std::string& error) const;
  [[noreturn]] void fail(std::uint64_t line, const std::string& what,
                         Remedy remedy = Remedy::kNone) const;

  std::string path_;
  ReadOptions options_;
  Layout layout_;
  Layout found_;  // layout_ before the roles and the time units (what use_columns starts from)
  std::FILE* file_ = nullptr;
  void grow_buffer(std::size_t size);
  // Not zeroed (reads fill it); starts small, for the layout's sample, and grows to full
  // chunks as the rows are read.
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_ = 0;
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  bool plain_rows_ = false;  // numbers only: the one-pass row first
  std::uint64_t line_number_ = 0;
  std::uint64_t bytes_consumed_ = 0;
  std::uint64_t file_size_ = 0;
  std::vector<Line> pending_;  // sampled data lines not yet handed out
  std::size_t pending_pos_ = 0;
  std::string line_storage_;  // holds the current pending line's text
  std::uint64_t skipped_ = 0;
  std::string first_skip_;
  std::size_t estimated_rows_ = 0;
};

/// Split `line` on `delimiter` (' ' = runs of blanks), trimming blanks around each field.
void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& out);

/// True for a comment line (`#`, `%` or `//` first), which readers skip.
bool is_comment_line(std::string_view trimmed_line);
/// True when a line holds control bytes (NUL, or below 0x20 other than tab): binary noise.
bool looks_binary(std::string_view line);

/// Largest magnitude of a sensor reading accepted [any units]: the float range, which every
/// IMU's output and every firmware that applies a calibration lives in. Time is exempt.
inline constexpr double kMaxReading = 3.4028234663852886e38;

/// Parse a whole field as a finite double; false if it is not exactly one number.
bool parse_double(std::string_view field, double& value);

}  // namespace plumb::io
