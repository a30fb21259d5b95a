#pragma once
/// @file
/// A live recording: the byte stream of a serial IMU (or standard input, or a file) read
/// chunk by chunk, saved to a file line by line exactly as it arrived, parsed into samples
/// and fed to the live session, until a stop condition ends it. Any front end drives it the
/// same way and reads the same state: the terminal display of `plumb record` today, a web
/// view tomorrow.
///
///     capture::Recorder rec(source, "session.csv", options);
///     std::optional<capture::RecordEnd> end;
///     while (!(end = rec.poll())) draw(rec.state());   // or stop it: end = kStopped
///     rec.finish(*end);
///
/// The saved file holds whole lines only while recording (each written when its line end
/// arrives), so a crash loses at most the line that was arriving; every line count the
/// recorder reports, in its state and in its messages, is a count of the lines in that file.

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "plumb/capture/line_parser.hpp"
#include "plumb/capture/live_session.hpp"
#include "plumb/capture/live_snapshot.hpp"
#include "plumb/capture/mag_cloud.hpp"
#include "plumb/capture/mag_ellipsoid.hpp"
#include "plumb/capture/serial_port.hpp"

namespace plumb::capture {

/// Writes all `n` bytes of `data` to `fd`, retrying short and interrupted writes (a saved
/// stream must lose nothing); throws InputError naming `path` on a write error.
void write_all(int fd, const char* data, std::size_t n, const std::string& path);

/// How a recording is run and when it stops by itself.
struct RecorderOptions {
  LiveSessionOptions session;  ///< the protocol: still start, poses, coverage, rotation
  LineParserOptions parser;    ///< the stream's columns, time units, rate
  /// Stop as soon as the protocol is complete (else only at the end of the stream, the
  /// timeout, the interrupt or the front end's stop).
  bool stop_when_complete = false;
  double timeout_s = 0.0;  ///< stop after this long since the recorder started [s]; 0: never
  /// The longest line held while it arrives [bytes]: a sample line is under 200, so more is
  /// not a text stream of samples and the recording is refused.
  std::size_t max_line_bytes = std::size_t{1} << 16;
  /// After a stop other than the end of the stream, how long the line still arriving is read
  /// to its end [s] (it is arriving: a second at most); a line not ended by then is not saved.
  double finish_line_s = 1.0;
  int read_timeout_ms = 100;  ///< longest wait of one poll() for bytes [ms]
  /// When set (a signal handler may set it), the recording ends as RecordEnd::kInterrupted
  /// at the next poll(); not owned, may be null.
  const std::atomic<bool>* interrupt = nullptr;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// Why a recording ended.
enum class RecordEnd {
  kComplete,     ///< the protocol is complete (stop_when_complete)
  kClosed,       ///< the stream ended: end of file, or the port hung up
  kStopped,      ///< the front end stopped it (the user pressed Enter)
  kTimeout,      ///< RecorderOptions::timeout_s passed
  kInterrupted,  ///< RecorderOptions::interrupt was set (Ctrl-C)
};
/// A phrase for messages: "the protocol is complete", "timeout", ...
std::string_view to_string(RecordEnd end);

/// One live recording into one file.
class Recorder {
 public:
  /// Creates (truncates) `output` and reads `source`, which must outlive the recorder.
  /// Throws InputError when the options are invalid or the file cannot be created.
  Recorder(FdReader& source, std::string output, RecorderOptions options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Waits up to read_timeout_ms for bytes; saves the whole lines among them, parses them and
  /// feeds the session. Returns why the recording ends when a stop condition is met (checked
  /// in the order complete, closed, interrupted, timeout), else nullopt. Throws InputError
  /// when the stream is not a log of samples (no layout, no accelerometer, no time and no
  /// rate, a line longer than max_line_bytes); the lines saved before stay in the file.
  std::optional<RecordEnd> poll();

  /// Ends the recording for `end`: a line half received is read to its end (not for
  /// kClosed: a line cut off by the end of the stream is saved as it is), the last samples
  /// parsed, and the file flushed to disk. Call once, after poll() returned `end` or when the
  /// front end stops it.
  void finish(RecordEnd end);

  /// The state now.
  [[nodiscard]] RecorderState state() const;
  /// The live session (poses as the calibrators take them, the fit).
  [[nodiscard]] const LiveSession& session() const { return session_; }
  /// Lines in the saved file so far [1].
  [[nodiscard]] std::uint64_t lines_saved() const {
    return saved_newlines_ + (saved_partial_ ? 1 : 0);
  }
  /// Seconds since the recorder started.
  [[nodiscard]] double wall_s() const;

 private:
  void take_chunk(std::string_view chunk);
  void save(std::string_view bytes);
  void parse(std::string_view bytes);
  void consume();
  void read_last_line();

  FdReader& src_;
  std::string output_;
  RecorderOptions options_;
  int out_ = -1;
  LineSplitter splitter_;
  LineParser parser_;
  LiveSession session_;
  MagCloud mag_;
  MagEllipsoidTracker mag_fit_;
  std::vector<std::string> lines_;
  std::vector<LiveSample> samples_;
  std::string raw_tail_;  // bytes after the last newline, saved when their line ends
  std::string dropped_tail_;
  std::vector<char> buf_;
  std::uint64_t saved_newlines_ = 0;
  bool saved_partial_ = false;  // the file ends in a line without its end
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace plumb::capture
