#pragma once
/// @file
/// A log handed out one row at a time, in constant memory, whatever it is stored as: a text
/// log (LogReader), an accelerometer and a gyroscope file read in step, a bag. The streamed
/// stages (the noise analysis, apply) read through this interface, so a new format is one
/// more RowSource.

#include <cstdint>
#include <memory>
#include <string>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"

namespace plumb::io {

class RowSource {
 public:
  virtual ~RowSource() = default;

  /// The columns and what each holds; time in layout().time_units.
  [[nodiscard]] virtual const Layout& layout() const = 0;
  /// The log's name for messages (a file, or `acc.txt + gyro.txt`).
  [[nodiscard]] virtual const std::string& source() const = 0;
  /// The file that Row::line numbers count the lines of (the first of a pair).
  [[nodiscard]] virtual const std::string& path() const = 0;
  /// The next row; false at the end. Throws InputError on a malformed row (or counts it, when
  /// the source skips bad rows).
  virtual bool next(Row& row) = 0;
  /// Bytes read so far and in all, for progress.
  [[nodiscard]] virtual std::uint64_t bytes_read() const = 0;
  [[nodiscard]] virtual std::uint64_t total_bytes() const = 0;
  /// Rows skipped as malformed, and the first such message.
  [[nodiscard]] virtual std::uint64_t skipped_rows() const = 0;
  [[nodiscard]] virtual const std::string& first_skip_message() const = 0;
};

/// The rows of one log with every column.
std::unique_ptr<RowSource> open_rows(const std::string& path, const ReadOptions& options);
/// The rows of an accelerometer file and a gyroscope file read in step (imu_tk's layout: the
/// same samples, row by row, with the same timestamps; checked), or of one of them alone.
/// Magnetometer files are not taken (`paths.mag` must be empty).
std::unique_ptr<RowSource> open_rows(const SplitPaths& paths, const ReadOptions& options);

}  // namespace plumb::io
