// plumb record: guided live capture from a serial IMU (or standard input), a live terminal
// display of the protocol's progress, then the calibration of what was recorded.

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/capture/line_parser.hpp"
#include "plumb/capture/live_session.hpp"
#include "plumb/capture/serial_port.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::cli {
namespace {

struct RecordArgs {
  std::string port;
  int baud = 115200;
  bool use_stdin = false;
  std::string output, calibration;
  bool until_complete = false;
  std::string timeout;
  std::size_t min_poses = 20;
  double min_coverage = 0.5;
  double min_rotation_deg = 180;
  double still_start_s = 10;
  double min_hold_s = 2;
  io::ReadOptions read;  // --columns, --time-units, --rate
  std::string display = "auto";
  bool quiet = false;
};

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

// "10m", "90s", "1.5h", "600" (seconds) -> seconds; 0 when empty.
double parse_duration_s(const std::string& s) {
  if (s.empty()) return 0;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    throw CLI::ValidationError("--timeout", "expected a duration such as 90s, 10m or 1h");
  }
  const std::string unit = s.substr(used);
  const double f = unit.empty() || unit == "s"    ? 1
                   : unit == "m" || unit == "min" ? 60
                   : unit == "h"                  ? 3600
                                                  : -1;
  if (f < 0 || !(v > 0))
    throw CLI::ValidationError("--timeout", "expected a duration such as 90s, 10m or 1h");
  return v * f;
}

enum class End { kComplete, kClosed, kEnter, kTimeout, kInterrupted };

std::string_view end_text(End e) {
  switch (e) {
    case End::kComplete:
      return "the protocol is complete";
    case End::kClosed:
      return "end of input (the stream closed)";
    case End::kEnter:
      return "Enter pressed";
    case End::kTimeout:
      return "timeout";
    case End::kInterrupted:
      return "interrupted";
  }
  return "?";
}

// Writes every byte, retrying short writes; the saved stream must lose nothing.
void write_all(int fd, const char* data, std::size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw InputError(fmt::format("{}: write: {}", path, std::strerror(errno)));
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

// ---------------------------------------------------------------------------------------
// The live display: 80x24, ASCII, redrawn in place (cursor home, each line cleared to its
// end), so it reads the same on a local terminal, over SSH and under tmux.

constexpr std::size_t kWidth = 80;

struct Frame {
  std::vector<std::string> lines;
  void add(std::string s) {
    if (s.size() >= kWidth) s.resize(kWidth - 1);
    lines.push_back(std::move(s));
  }
};

std::string cell_mark(const capture::LiveSession& s, int cell, int now, int next) {
  if (cell == now) return "*";
  const int n = s.cell_counts()[static_cast<std::size_t>(cell)];
  if (n > 0) return n > 9 ? "9" : fmt::format("{}", n);
  if (cell == next) return "?";
  return ".";
}

std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> out;
  std::string line;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t sp = text.find(' ', pos);
    if (sp == std::string::npos) sp = text.size();
    const std::string word = text.substr(pos, sp - pos);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    pos = sp + 1;
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

Frame render(const RecordArgs& a, const std::string& source, const capture::LiveSession& s,
             const capture::LineParser& p, double wall_s, bool enter_ends) {
  Frame f;
  f.add(fmt::format("plumb record  {} -> {}", source, a.output));
  f.add(fmt::format("{:.1f} s recorded ({:.0f} s wall)  {} lines  {} bad  {} samples",
                    s.elapsed_s(), wall_s, p.lines(), p.bad_lines(), p.samples()));
  f.add("");
  std::string state;
  switch (s.state()) {
    case capture::LiveState::kWaiting:
      state = p.layout() ? "WAITING FOR DATA" : "WAITING FOR DATA (reading the layout)";
      break;
    case capture::LiveState::kStillStart:
      state = fmt::format("STILL START: keep it still {:.1f} s more", s.still_start_remaining_s());
      break;
    case capture::LiveState::kStill:
      state = s.still_for_s() < a.min_hold_s
                  ? fmt::format("HOLD STILL  {:.1f} s (a pose after {:.1f} s)", s.still_for_s(),
                                a.min_hold_s)
                  : fmt::format("HOLD STILL  {:.1f} s  pose captured: turn to the next",
                                s.still_for_s());
      break;
    case capture::LiveState::kMoving:
      state = "MOVING";
      break;
  }
  f.add("state:     " + state);
  f.add(fmt::format("poses:     {} of {}", s.poses().size(), a.min_poses));
  const int need = static_cast<int>(std::ceil(a.min_coverage * capture::kCoverageCells - 1e-9));
  f.add(fmt::format("coverage:  {} of {} direction cells (need {})", s.cells_covered(),
                    capture::kCoverageCells, need));
  if (s.has_gyro())
    f.add(fmt::format("rotation:  about x {:.0f}  y {:.0f}  z {:.0f} deg (need {:.0f} each)",
                      s.rotation_deg()[0], s.rotation_deg()[1], s.rotation_deg()[2],
                      a.min_rotation_deg));
  else
    f.add("rotation:  no gyroscope columns");
  if (s.fit() && s.fit_ok() && s.fit_poses() <= 9)
    f.add(fmt::format("residual:  none yet: {} poses fit the 9 parameters exactly", s.fit_poses()));
  else if (s.fit() && s.fit_ok())
    f.add(fmt::format("residual:  {:.6f} g RMS of |a| - g over {} poses (accelerometer fit)",
                      s.fit()->rmse_after, s.fit_poses()));
  else if (!s.fit_message().empty())
    f.add("residual:  no fit yet: " + s.fit_message());
  else
    f.add(fmt::format("residual:  the fit runs from {} poses", s.options().fit.min_poses));
  const int next = s.suggested_cell();
  const auto completion = s.completion();
  if (completion.complete)
    f.add("next:      COMPLETE");
  else if (!s.still_start_done())
    f.add("next:      keep the sensor still on the table");
  else if (next >= 0)
    f.add("next:      turn the sensor so that " + capture::coverage_cell_name(next) + " points up");
  else
    f.add("next:      any new orientation");
  f.add("");
  f.add("gravity: body axes pointing up   N poses in the cell  * now  ? next  . none");
  static const char* kAz[] = {"+X", "+X+Y", "+Y", "-X+Y", "-X", "-X-Y", "-Y", "+X-Y"};
  std::string head = "             ";
  for (const char* az : kAz) head += fmt::format("{:<6}", az);
  f.add(head);
  const int now = s.samples() > 0 ? capture::coverage_cell_of(s.current_direction()) : -1;
  auto ring = [&](const char* name, int first) {
    std::string row = fmt::format("  {:<11}", name);
    for (int k = 0; k < 8; ++k) row += fmt::format("{:<6}", cell_mark(s, first + k, now, next));
    f.add(row);
  };
  f.add(fmt::format("  {:<11}{:>24}{}", "+Z", "", cell_mark(s, 0, now, next)));
  ring("+Z, 45 up", 1);
  ring("level", 9);
  ring("-Z, 45 up", 17);
  f.add(fmt::format("  {:<11}{:>24}{}", "-Z", "",
                    cell_mark(s, capture::kCoverageCells - 1, now, next)));
  f.add("");
  if (completion.complete) {
    f.add("COMPLETE: stopping to calibrate");
  } else {
    std::string missing = "missing: ";
    for (std::size_t i = 0; i < completion.missing.size(); ++i)
      missing += (i ? "; " : "") + completion.missing[i];
    auto lines = wrap(missing, kWidth - 1);
    for (std::size_t i = 0; i < lines.size() && i < 2; ++i)
      f.add(i == 1 && lines.size() > 2 ? lines[i].substr(0, kWidth - 5) + " ..." : lines[i]);
  }
  while (f.lines.size() < 23) f.add("");
  f.add(enter_ends ? "Enter: stop and calibrate    Ctrl-C: stop, keep the recording"
                   : "stops when complete or at the end of input");
  return f;
}

void draw(const Frame& f) {
  std::string out = "\x1b[H";
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    out += f.lines[i];
    out += "\x1b[K";
    if (i + 1 < f.lines.size()) out += "\r\n";
  }
  out += "\x1b[J";
  write_all(STDOUT_FILENO, out.data(), out.size(), "stdout");
}

// ---------------------------------------------------------------------------------------

std::string default_calibration_path(const std::string& output) {
  std::filesystem::path p(output);
  return (p.parent_path() / (p.stem().string() + ".calib.yaml")).string();
}

// The recording calibrated as `plumb calibrate` would (one pipeline, one file layout), and
// its brief summary printed.
void calibrate_recording(const RecordArgs& a, const std::string& cal_path) {
  io::ReadOptions ro = a.read;
  ro.skip_bad_rows = true;  // the stream's bad lines were counted already
  const io::ImuLog log = io::read_log(a.output, ro);
  for (const auto& w : log.warnings) note(a.quiet, "warning: " + w);
  if (!log.has_accel())
    throw InputError(fmt::format("{}: no accelerometer columns to calibrate", a.output));
  calib::CalibrationOptions o;
  o.accel.detector.min_still_start_s =
      std::min(o.accel.detector.min_still_start_s, a.still_start_s);
  o.generator = std::string("plumb ") + PLUMB_VERSION + " record";
  const calib::CalibrationResult r = calib::calibrate(log, o);
  for (const auto& n : r.notes) note(a.quiet, n);
  const auto& fit = r.accel->fit;
  const std::string au(to_string(fit.model.output_units));
  fmt::print("accelerometer: {} poses, RMSE of |a| - g {:.6f} {} ({}) -> {:.6f} {}\n",
             r.accel->poses.size(), fit.rmse_before, au, fit.before_model, fit.rmse_after, au);
  if (r.gyro)
    fmt::print(
        "gyroscope:     {} motions, gravity-prediction error {:.4f} deg ({}) -> {:.4f} deg\n",
        r.gyro->motions_used, r.gyro->rms_before_deg, calib::to_string(r.gyro->before_model),
        r.gyro->rms_after_deg);
  if (r.mag)
    fmt::print("magnetometer:  {} samples, RMS of |m| - r {:.3f} % ({}) -> {:.3f} %\n",
               r.mag->samples, r.mag->rmse_before_percent, r.mag->before_model,
               r.mag->rmse_after_percent);
  for (const auto& w : r.warnings) note(a.quiet, "warning: " + w);
  io::write_calibration(r.calibration, cal_path, {a.output});
  fmt::print("wrote {}\n", cal_path);
  std::fflush(stdout);
}

// The arguments checked before anything is opened.
void check_args(const RecordArgs& a) {
  if (a.use_stdin == !a.port.empty())
    throw CLI::ValidationError("record", "give either --port PATH or --stdin");
  // stdin's file too: `record --stdin -o s.csv < s.csv` would truncate what it is to read.
  check_files({a.use_stdin ? std::string(io::kStdStream) : a.port},
              {{"the session", a.output},
               {"the calibration",
                a.calibration.empty() ? default_calibration_path(a.output) : a.calibration}});
  if (!capture::is_supported_baud(a.baud))
    throw CLI::ValidationError("--baud", fmt::format("{} is not a supported baud rate", a.baud));
}

capture::LiveSessionOptions session_options(const RecordArgs& a) {
  capture::LiveSessionOptions so;
  so.min_poses = a.min_poses;
  so.min_coverage = a.min_coverage;
  so.min_rotation_deg = a.min_rotation_deg;
  so.still_start_s = a.still_start_s;
  so.min_hold_s = a.min_hold_s;
  std::string why;
  if (!so.IsValid(&why)) throw CLI::ValidationError("record", why);
  return so;
}

// Ctrl-C and SIGTERM end the capture (not the process), typed keys are not echoed over the
// display; all put back as they were when the recording is over, and the cursor shown again.
class TerminalGuard {
 public:
  TerminalGuard(bool show, bool enter_ends) : show_(show) {
    g_interrupted = false;
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
    // Typed keys are not echoed over the display; Enter is still read.
    echo_off_ = enter_ends && show && ::tcgetattr(STDIN_FILENO, &tty_before_) == 0;
    if (echo_off_) {
      termios t = tty_before_;
      t.c_lflag &= ~static_cast<tcflag_t>(ECHO);
      ::tcsetattr(STDIN_FILENO, TCSANOW, &t);
    }
  }
  ~TerminalGuard() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
    if (echo_off_) ::tcsetattr(STDIN_FILENO, TCSANOW, &tty_before_);
    if (show_) {
      const char* s = "\x1b[?25h\r\n";
      (void)!::write(STDOUT_FILENO, s, std::strlen(s));
    }
  }
  TerminalGuard(const TerminalGuard&) = delete;
  TerminalGuard& operator=(const TerminalGuard&) = delete;

 private:
  bool show_, echo_off_ = false;
  struct sigaction old_int_ = {};
  struct sigaction old_term_ = {};
  termios tty_before_{};
};

// True when a line was typed on the terminal (Enter ends an interactive recording).
bool enter_pressed() {
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (::poll(&p, 1, 0) > 0 && (p.revents & POLLIN)) {
    char c[256];
    const ssize_t n = ::read(STDIN_FILENO, c, sizeof c);
    if (n > 0 && std::memchr(c, '\n', static_cast<std::size_t>(n)) != nullptr) return true;
  }
  return false;
}

// The longest line the capture holds while it arrives [bytes]: a sample line is under 200.
constexpr std::size_t kMaxLineBytes = 1 << 16;

// One live capture: the stream read, saved line by line and fed to the session, until it
// ends; then its last line finished and the summary printed.
class Capture {
 public:
  Capture(const RecordArgs& a, capture::FdReader& src, const std::string& source, int out,
          const capture::LiveSessionOptions& so, const capture::LineParserOptions& po, bool show,
          bool enter_ends)
      : a_(a),
        src_(src),
        source_(source),
        out_(out),
        rate_given_(po.read.rate_hz.has_value()),
        show_(show),
        enter_ends_(enter_ends),
        parser_(po),
        session_(so),
        buf_(1 << 16),
        t0_(std::chrono::steady_clock::now()) {}

  // The read loop: until the protocol is complete, the stream closes, Ctrl-C, the timeout or
  // Enter; the display redrawn every 0.1 s.
  End read_until_end(double timeout_s) {
    while (true) {
      const capture::ReadResult r = src_.read_some(buf_.data(), buf_.size(), 100);
      if (r.status == capture::ReadStatus::kData)
        take_chunk(std::string_view(buf_.data(), r.bytes));
      if (a_.until_complete && session_.complete()) return End::kComplete;
      if (r.status == capture::ReadStatus::kClosed) return End::kClosed;
      if (g_interrupted) return End::kInterrupted;
      if (timeout_s > 0 && wall() >= timeout_s) return End::kTimeout;
      if (enter_ends_ && enter_pressed()) return End::kEnter;
      if (show_ && wall() >= next_draw_) {
        draw(render(a_, source_, session_, parser_, wall(), enter_ends_));
        next_draw_ = wall() + 0.1;
      }
    }
  }

  // The saved session ends in a whole line: a line half received when plumb stopped reading
  // is read to its end (it is arriving: a second at most), so a recalibration of the file
  // sees what record saw. A line cut off by the end of the stream is data as it is.
  void finish_last_line(End end) {
    if (end != End::kClosed && !raw_tail_.empty()) {
      const auto until = wall() + 1.0;
      while (wall() < until) {
        const capture::ReadResult r = src_.read_some(buf_.data(), buf_.size(), 100);
        if (r.status == capture::ReadStatus::kClosed) break;
        if (r.status != capture::ReadStatus::kData) continue;
        const std::string_view chunk(buf_.data(), r.bytes);
        const std::size_t nl = chunk.find('\n');
        const std::string_view rest =
            chunk.substr(0, nl == std::string_view::npos ? chunk.size() : nl + 1);
        raw_tail_.append(rest);
        parse(rest);
        if (nl != std::string_view::npos) break;
      }
      if (raw_tail_.back() != '\n') dropped_tail_.swap(raw_tail_);
    }
    if (!raw_tail_.empty()) write_all(out_, raw_tail_.data(), raw_tail_.size(), a_.output);
    if (auto last = splitter_.finish(); last && end == End::kClosed)
      parser_.add_line(*last, samples_);
    parser_.finish(samples_);
    consume();
    if (show_) draw(render(a_, source_, session_, parser_, wall(), enter_ends_));
  }

  // What was received and saved, and what the protocol still misses; the completion returned.
  capture::Completion print_summary(End end) const {
    const auto completion = session_.completion();
    std::string bad;
    if (parser_.bad_lines() > 0)
      bad = fmt::format(" ({} bad, first: {})", parser_.bad_lines(), parser_.first_bad_message());
    if (show_) fmt::print("\x1b[?25h\n");
    fmt::print("record: ended: {}\n", end_text(end));
    fmt::print("record: {} lines{}, {} samples over {:.1f} s, saved to {}\n", parser_.lines(), bad,
               parser_.samples(), session_.elapsed_s(), a_.output);
    fmt::print("record: {} poses, coverage {} of {} cells{}\n", session_.poses().size(),
               session_.cells_covered(), capture::kCoverageCells,
               session_.has_gyro()
                   ? fmt::format(", rotation about x/y/z {:.0f}/{:.0f}/{:.0f} deg",
                                 session_.rotation_deg()[0], session_.rotation_deg()[1],
                                 session_.rotation_deg()[2])
                   : std::string());
    if (!dropped_tail_.empty())
      fmt::print(
          "record: the last {} bytes, a line still arriving when recording stopped, are not "
          "saved\n",
          dropped_tail_.size());
    if (completion.complete) {
      fmt::print("record: protocol complete\n");
    } else {
      fmt::print("record: protocol incomplete; missing: {}\n", fmt::join(completion.missing, "; "));
    }
    std::fflush(stdout);
    return completion;
  }

  [[nodiscard]] std::uint64_t lines() const { return parser_.lines(); }

 private:
  double wall() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

  // One chunk read: saved, split into lines, parsed, fed to the session.
  void take_chunk(std::string_view chunk) {
    // Save through the last newline of the chunk: whole lines, each written as it ends.
    const std::size_t nl = chunk.rfind('\n');
    if (nl != std::string_view::npos) {
      raw_tail_.append(chunk.substr(0, nl + 1));
      write_all(out_, raw_tail_.data(), raw_tail_.size(), a_.output);
      raw_tail_.assign(chunk.substr(nl + 1));
    } else {
      raw_tail_.append(chunk);
    }
    // The unfinished line is held until it ends: bounded, so a stream without newlines
    // cannot fill memory; the whole lines before it stay saved.
    if (raw_tail_.size() > kMaxLineBytes)
      throw InputError(fmt::format(
          "{}: more than {} bytes without a line end: not a text stream of samples (the {} "
          "lines before are saved in {})",
          source_, kMaxLineBytes, parser_.lines(), a_.output));
    parse(chunk);
    consume();
  }

  void parse(std::string_view bytes) {
    splitter_.feed(bytes, lines_);
    for (const auto& l : lines_) parser_.add_line(l, samples_);
    lines_.clear();
  }

  // The parsed samples into the session; the stream's layout checked once it is known, and
  // each new pose announced when there is no display.
  void consume() {
    for (const auto& s : samples_) {
      const bool g = s.gyro_raw.allFinite();
      session_.add(s.t_s, s.accel_raw, g ? &s.gyro_raw : nullptr);
    }
    samples_.clear();
    if (!parser_.layout_error().empty())
      throw InputError(fmt::format("{}: {}", source_, parser_.layout_error()));
    if (const auto& L = parser_.layout()) {
      if (!L->has(io::Role::kAx))
        throw InputError(fmt::format("{}: no accelerometer columns in the stream ({})", source_,
                                     fmt::join(L->names, ",")));
      if (!L->has(io::Role::kTime) && !rate_given_ && !L->preamble_rate_hz)
        throw InputError(fmt::format("{}: the stream has no time column; pass --rate HZ", source_));
    }
    if (!show_ && session_.poses().size() > announced_) {
      announced_ = session_.poses().size();
      note(a_.quiet,
           fmt::format("pose {} at {:.1f} s, coverage {} of {} cells", announced_,
                       session_.elapsed_s(), session_.cells_covered(), capture::kCoverageCells));
    }
  }

  const RecordArgs& a_;
  capture::FdReader& src_;
  const std::string& source_;
  const int out_;
  const bool rate_given_, show_, enter_ends_;
  capture::LineSplitter splitter_;
  capture::LineParser parser_;
  capture::LiveSession session_;
  std::vector<std::string> lines_;
  std::vector<capture::LiveSample> samples_;
  std::string raw_tail_;  // bytes after the last newline, saved when their line ends
  std::string dropped_tail_;
  std::vector<char> buf_;
  const std::chrono::steady_clock::time_point t0_;
  double next_draw_ = 0;
  std::size_t announced_ = 0;
};

void run(const RecordArgs& a) {
  check_args(a);
  const double timeout_s = parse_duration_s(a.timeout);
  const std::string cal_path =
      a.calibration.empty() ? default_calibration_path(a.output) : a.calibration;
  const capture::LiveSessionOptions so = session_options(a);
  capture::LineParserOptions po;
  po.read = a.read;

  capture::FdReader src =
      a.use_stdin ? capture::stdin_reader() : capture::open_serial_port(a.port, a.baud);
  const std::string source = a.use_stdin ? std::string("stdin") : a.port;
  const int out = ::open(a.output.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0)
    throw InputError(fmt::format("{}: cannot create: {}", a.output, std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{out};

  const bool enter_ends = !a.until_complete && !a.use_stdin && ::isatty(STDIN_FILENO);
  const bool show = a.display == "always" ||
                    (a.display == "auto" && !a.until_complete && ::isatty(STDOUT_FILENO));
  const TerminalGuard terminal(show, enter_ends);
  if (show) {
    const char* s = "\x1b[?25l\x1b[2J";
    write_all(STDOUT_FILENO, s, std::strlen(s), "stdout");
  }

  Capture cap(a, src, source, out, so, po, show, enter_ends);
  const End end = cap.read_until_end(timeout_s);
  cap.finish_last_line(end);
  const capture::Completion completion = cap.print_summary(end);
  ::fsync(out);

  if (!completion.complete && end != End::kEnter)
    throw DataError(fmt::format(
        "the recording ended before the protocol was complete (missing: {}); all {} lines "
        "received are in {}; `plumb calibrate {}` tries anyway",
        fmt::join(completion.missing, "; "), cap.lines(), a.output, a.output));
  calibrate_recording(a, cal_path);
}

}  // namespace

void add_record(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  auto* sub = app.add_subcommand(
      "record", "Record from a serial IMU with live guidance, then calibrate the recording");
  sub->add_option("--port", a->port, "Serial port to read (e.g. /dev/ttyACM0)");
  sub->add_option("--baud", a->baud, "Baud rate")->capture_default_str();
  sub->add_flag("--stdin", a->use_stdin, "Read the stream from standard input instead");
  sub->add_option("-o,--output", a->output, "Save the raw stream here (CSV, as received)")
      ->required();
  sub->add_option("--calibration", a->calibration,
                  "Calibration file to write (default: <output stem>.calib.yaml beside -o)")
      ->check(output_path());
  sub->add_flag("--until-complete", a->until_complete,
                "Non-interactive: no display, no Enter; stop when complete, at the end of "
                "input or at --timeout");
  sub->add_option("--timeout", a->timeout, "Stop after this long (90s, 10m, 1h)");
  sub->add_option("--min-poses", a->min_poses, "Poses the protocol needs, still start included")
      ->capture_default_str()
      ->check(CLI::Range(9, 10000));
  sub->add_option("--min-coverage", a->min_coverage,
                  "Fraction of the 26 direction cells the poses must cover")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--min-rotation", a->min_rotation_deg,
                  "Rotation about every body axis the gyroscope needs [deg]")
      ->capture_default_str()
      ->check(non_negative());
  sub->add_option("--still-start", a->still_start_s, "Still start to count down [s]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--hold", a->min_hold_s, "A still stretch becomes a pose after this long [s]")
      ->capture_default_str()
      ->check(positive());
  add_layout_flags(*sub, a->read, true);
  sub->add_option("--display", a->display,
                  "Live display: auto (when stdout is a terminal), "
                  "always or never")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "always", "never"}));
  sub->add_flag("-q,--quiet", a->quiet, "Print only the summary");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
