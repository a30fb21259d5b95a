#pragma once
/// @file
/// Incremental parsing of a live text stream (a serial IMU printing CSV lines): bytes in,
/// complete lines out (LineSplitter), and each line read as one sample (LineParser).
///
/// The layout is decided exactly as the log reader decides it, by LogReader itself over the
/// first lines of the stream, so the live view and the calibration that later reads the
/// saved stream agree on the columns, the delimiter and the time units. Lines that do not
/// fit the layout (a half line at connect, a reset banner, noise on the wire) are counted,
/// never fatal.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "plumb/io/log_reader.hpp"

namespace plumb::capture {

/// Cuts a byte stream into lines at LF; a CR before the LF, and a UTF-8 byte-order mark at
/// the very start, are dropped.
class LineSplitter {
 public:
  /// Longest line kept [bytes]; a longer run without LF is cut there and counted as a line
  /// (a binary stream at the wrong baud rate must not grow memory without bound).
  explicit LineSplitter(std::size_t max_line_bytes = 4096) : max_line_(max_line_bytes) {}

  /// Appends the complete lines in `bytes` (without their terminators) to `lines`; a partial
  /// last line is kept for the next call.
  void feed(std::string_view bytes, std::vector<std::string>& lines);
  /// At the end of the stream: the partial last line, if there is one.
  std::optional<std::string> finish();
  /// Bytes fed so far.
  [[nodiscard]] std::uint64_t bytes() const { return bytes_; }

 private:
  std::size_t max_line_;
  std::string partial_;
  std::uint64_t bytes_ = 0;
  bool at_start_ = true;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One line of the stream read as a sample. Sensors the layout lacks are NaN.
struct LiveSample {
  std::uint64_t line = 0;  ///< 1-based line number in the stream
  double t_s = 0.0;        ///< time [s]: the time column, else line count / rate; NaN if neither
  Eigen::Vector3d accel_raw = Eigen::Vector3d::Constant(kNaN);  ///< [accel input units]
  Eigen::Vector3d gyro_raw = Eigen::Vector3d::Constant(kNaN);   ///< [gyro input units]
  Eigen::Vector3d mag_raw = Eigen::Vector3d::Constant(kNaN);    ///< [mag input units]
  double temp_c = kNaN;                                         ///< [degC]
};

struct LineParserOptions {
  /// Explicit columns, time units, rate, as for the log reader (`--columns`, `--rate`, ...).
  io::ReadOptions read;
  /// Lines (not blank, not comments) held back before the layout is decided.
  std::size_t layout_lines = 32;
  /// Give up deciding a layout after this many lines (the stream is not a log).
  std::size_t max_layout_lines = 2048;

  bool IsValid(std::string* error) const;
};

/// Reads lines as samples. Before the layout is decided lines are held back; the call that
/// decides it hands out every held data line at once, in order.
class LineParser {
 public:
  explicit LineParser(LineParserOptions options = {});

  /// Reads one line (as LineSplitter gives it) and appends the samples it releases to `out`.
  void add_line(std::string_view line, std::vector<LiveSample>& out);
  /// At the end of the stream: decides the layout from what was held back, if it is still
  /// open, and releases those samples.
  void finish(std::vector<LiveSample>& out);

  /// The layout, once decided.
  [[nodiscard]] const std::optional<io::Layout>& layout() const { return layout_; }
  /// Why no layout could be decided (after max_layout_lines or at finish), else empty.
  [[nodiscard]] const std::string& layout_error() const { return layout_error_; }
  [[nodiscard]] std::uint64_t lines() const { return line_number_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_; }
  /// Lines that did not fit the layout, and what was wrong with the first of them
  /// (`line 17: expected 7 fields, found 4`).
  [[nodiscard]] std::uint64_t bad_lines() const { return bad_; }
  [[nodiscard]] const std::string& first_bad_message() const { return first_bad_; }
  /// Lines read before the data as a preamble or the header (not bad).
  [[nodiscard]] std::uint64_t header_lines() const { return header_lines_; }
  /// Samples whose time did not increase (a device reset): dropped and counted as bad.
  [[nodiscard]] std::uint64_t time_reversals() const { return reversals_; }

 private:
  struct Held {
    std::uint64_t number;
    std::string text;
  };
  bool try_decide(bool final);
  void replay_held(std::vector<LiveSample>& out);
  void parse(std::uint64_t number, std::string_view text, std::vector<LiveSample>& out);
  void bad(std::uint64_t number, const std::string& why);

  LineParserOptions options_;
  std::optional<io::Layout> layout_;
  std::string layout_error_;
  std::vector<Held> held_;
  std::size_t held_content_ = 0;  // held lines that are not blank or comments
  std::size_t next_attempt_ = 0;
  std::uint64_t line_number_ = 0;
  std::uint64_t samples_ = 0, bad_ = 0, header_lines_ = 0, reversals_ = 0;
  std::string first_bad_;
  std::vector<std::string_view> fields_;
  double time_scale_ = 1.0;  // seconds per unit of the time column
  double rate_hz_ = 0.0;     // for a layout without a time column
  double last_t_s_ = -1e300;
};

}  // namespace plumb::capture
