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

/// The accelerometer fit of the live session, as a front end shows it.
enum class LiveFitStatus {
  kNotRun,  ///< fewer poses than the fit needs
  kExact,   ///< fitted, but the poses are so few that they fit the 9 parameters exactly
  kFitted,  ///< fitted: `fit_rmse` holds the residual
  kFailed,  ///< the last attempt failed: `fit_message` says why
};

/// Everything a front end shows at one moment, as data.
struct RecorderState {
  // The stream and the file.
  std::string source;             ///< the port's path, or "stdin"
  std::string output;             ///< the file the stream is saved in
  double wall_s = 0.0;            ///< since the recorder started [s]
  std::uint64_t lines_saved = 0;  ///< lines in the saved file [1]
  std::uint64_t lines_read = 0;   ///< lines the parser read (a line over 4096 bytes is cut) [1]
  std::uint64_t bad_lines = 0;    ///< lines that did not fit the layout [1]
  std::string first_bad_message;  ///< "line 17: expected 7 fields, found 4", or empty
  std::uint64_t samples = 0;      ///< samples parsed [1]
  bool layout_known = false;      ///< the stream's columns are decided
  std::size_t dropped_tail_bytes = 0;  ///< bytes of a line still arriving at the stop, unsaved

  // The sensor now.
  LiveState state = LiveState::kWaiting;  ///< waiting, still start, still or moving
  double recorded_s = 0.0;                ///< time span of the samples [s]
  double still_start_remaining_s = 0.0;   ///< still start still to hold [s], 0 once done
  bool still_start_done = false;          ///< the still start has been held
  double still_for_s = 0.0;               ///< length of the current still hold [s], 0 moving
  double min_hold_s = 0.0;                ///< a hold this long is a pose [s]
  int current_cell = -1;                  ///< coverage cell pointing up now, -1 before data

  // The protocol so far.
  std::size_t poses = 0;                          ///< poses captured, the still start included [1]
  std::size_t min_poses = 0;                      ///< poses the protocol needs [1]
  std::array<int, kCoverageCells> cell_counts{};  ///< poses in each coverage cell [1]
  int cells_covered = 0;                          ///< cells holding a pose [1]
  int cells_needed = 0;                           ///< cells the protocol needs [1]
  int suggested_cell = -1;  ///< the cell to fill next, -1 when every cell is covered
  bool has_gyro = false;    ///< the stream has gyroscope columns
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  ///< about body x, y, z [deg]
  double min_rotation_deg = 0.0;  ///< rotation the protocol needs about each axis [deg]

  // The live accelerometer fit.
  LiveFitStatus fit = LiveFitStatus::kNotRun;  ///< see LiveFitStatus
  double fit_rmse = 0.0;                       ///< RMS of |a| − g [g] when kFitted
  std::size_t fit_poses = 0;                   ///< poses of the last fit [1]
  std::size_t fit_min_poses = 0;               ///< the fit runs from this many poses [1]
  std::string fit_message;                     ///< why the last attempt failed, when kFailed

  Completion completion;  ///< complete, or what the protocol still misses
};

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
