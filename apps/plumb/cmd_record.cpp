// plumb record: guided live capture from a serial IMU (or standard input), a live terminal
// display of the protocol's progress, then the calibration of what was recorded.

#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/capture/live_session.hpp"
#include "plumb/capture/recorder.hpp"
#include "plumb/capture/serial_port.hpp"
#include "plumb/core/error.hpp"
#include "plumb/history/store.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/html_report.hpp"
#include "plumb/view/state_json.hpp"
#include "view_server.hpp"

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
  std::string store, device;   // the calibration store the session is added to
  options::ViewSettings view;  // --view, --view-any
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

std::string cell_mark(const capture::RecorderState& s, int cell, int next) {
  if (cell == s.current_cell) return "*";
  const int n = s.cell_counts[static_cast<std::size_t>(cell)];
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

std::string state_line(const capture::RecorderState& s) {
  switch (s.state) {
    case capture::LiveState::kWaiting:
      return s.layout_known ? "WAITING FOR DATA" : "WAITING FOR DATA (reading the layout)";
    case capture::LiveState::kStillStart:
      return fmt::format("STILL START: keep it still {:.1f} s more", s.still_start_remaining_s);
    case capture::LiveState::kStill:
      return s.still_for_s < s.min_hold_s
                 ? fmt::format("HOLD STILL  {:.1f} s (a pose after {:.1f} s)", s.still_for_s,
                               s.min_hold_s)
                 : fmt::format("HOLD STILL  {:.1f} s  pose captured: turn to the next",
                               s.still_for_s);
    case capture::LiveState::kMoving:
      return "MOVING";
  }
  return "?";
}

std::string fit_line(const capture::RecorderState& s) {
  switch (s.fit) {
    case capture::LiveFitStatus::kExact:
      return fmt::format("residual:  none yet: {} poses fit the 9 parameters exactly", s.fit_poses);
    case capture::LiveFitStatus::kFitted:
      return fmt::format("residual:  {:.6f} g RMS of |a| - g over {} poses (accelerometer fit)",
                         s.fit_rmse, s.fit_poses);
    case capture::LiveFitStatus::kFailed:
      return "residual:  no fit yet: " + s.fit_message;
    case capture::LiveFitStatus::kNotRun:
      break;
  }
  return fmt::format("residual:  the fit runs from {} poses", s.fit_min_poses);
}

// The progress: what the sensor is doing, the protocol's counts, what to do next.
void add_progress(Frame& f, const capture::RecorderState& s) {
  f.add(fmt::format("{:.1f} s recorded ({:.0f} s wall)  {} lines  {} bad  {} samples", s.recorded_s,
                    s.wall_s, s.lines_saved, s.bad_lines, s.samples));
  f.add("");
  f.add("state:     " + state_line(s));
  f.add(fmt::format("poses:     {} of {}", s.poses, s.min_poses));
  f.add(fmt::format("coverage:  {} of {} direction cells (need {})", s.cells_covered,
                    capture::kCoverageCells, s.cells_needed));
  if (s.has_gyro)
    f.add(fmt::format("rotation:  about x {:.0f}  y {:.0f}  z {:.0f} deg (need {:.0f} each)",
                      s.rotation_deg[0], s.rotation_deg[1], s.rotation_deg[2], s.min_rotation_deg));
  else
    f.add("rotation:  no gyroscope columns");
  f.add(fit_line(s));
  if (s.completion.complete)
    f.add("next:      COMPLETE");
  else if (!s.still_start_done)
    f.add("next:      keep the sensor still on the table");
  else if (s.suggested_cell >= 0)
    f.add("next:      turn the sensor so that " + capture::coverage_cell_name(s.suggested_cell) +
          " points up");
  else
    f.add("next:      any new orientation");
}

// The coverage map: one mark a direction cell, in rings from +Z down.
void add_map(Frame& f, const capture::RecorderState& s) {
  const int next = s.suggested_cell;
  f.add("gravity: body axes pointing up   N poses in the cell  * now  ? next  . none");
  static const char* kAz[] = {"+X", "+X+Y", "+Y", "-X+Y", "-X", "-X-Y", "-Y", "+X-Y"};
  std::string head = "             ";
  for (const char* az : kAz) head += fmt::format("{:<6}", az);
  f.add(head);
  auto ring = [&](const char* name, int first) {
    std::string row = fmt::format("  {:<11}", name);
    for (int k = 0; k < 8; ++k) row += fmt::format("{:<6}", cell_mark(s, first + k, next));
    f.add(row);
  };
  f.add(fmt::format("  {:<11}{:>24}{}", "+Z", "", cell_mark(s, 0, next)));
  ring("+Z, 45 up", 1);
  ring("level", 9);
  ring("-Z, 45 up", 17);
  f.add(fmt::format("  {:<11}{:>24}{}", "-Z", "", cell_mark(s, capture::kCoverageCells - 1, next)));
}

Frame render(const capture::RecorderState& s, bool enter_ends, const std::string& view_url) {
  Frame f;
  f.add(fmt::format("plumb record  {} -> {}", s.source, s.output) +
        (view_url.empty() ? "" : "  view: " + view_url));
  add_progress(f, s);
  f.add("");
  add_map(f, s);
  f.add("");
  if (s.completion.complete) {
    f.add("COMPLETE: stopping to calibrate");
  } else {
    std::string missing = "missing: ";
    for (std::size_t i = 0; i < s.completion.missing.size(); ++i)
      missing += (i ? "; " : "") + s.completion.missing[i];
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
  capture::write_all(STDOUT_FILENO, out.data(), out.size(), "stdout");
}

// ---------------------------------------------------------------------------------------

std::string default_calibration_path(const std::string& output) {
  std::filesystem::path p(output);
  return (p.parent_path() / (p.stem().string() + ".calib.yaml")).string();
}

// The recording calibrated as `plumb calibrate` would (one pipeline, one file layout), and
// its brief summary printed; the log and the result kept for the live page.
struct Calibrated {
  io::ImuLog log;
  calib::CalibrationResult result;
};

Calibrated calibrate_recording(const RecordArgs& a, const std::string& cal_path) {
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
  for (const auto& n : messages(r.diagnostics, Severity::kNote)) note(a.quiet, n);
  const auto& fit = r.accel->fit;
  const std::string au(to_string(fit.model.output_units));
  fmt::print("accelerometer: {} poses, RMSE of |a| - g {:.6f} {} ({}) -> {:.6f} {}\n",
             r.accel->poses.size(), fit.rmse_before, au, calib::to_string(fit.before_model),
             fit.rmse_after, au);
  if (r.gyro)
    fmt::print(
        "gyroscope:     {} motions, gravity-prediction error {:.4f} deg ({}) -> {:.4f} deg\n",
        r.gyro->motions_used, r.gyro->rms_before_deg, calib::to_string(r.gyro->before_model),
        r.gyro->rms_after_deg);
  if (r.mag)
    fmt::print("magnetometer:  {} samples, RMS of |m| - r {:.3f} % ({}) -> {:.3f} %\n",
               r.mag->samples, r.mag->rmse_before_percent, calib::to_string(r.mag->before_model),
               r.mag->rmse_after_percent);
  for (const auto& w : messages(r.diagnostics, Severity::kWarning)) note(a.quiet, "warning: " + w);
  io::write_calibration(r.calibration, cal_path, {a.output});
  fmt::print("wrote {}\n", cal_path);
  if (!a.store.empty()) {
    history::Store store(a.store, history::Store::Access::kReadWrite);
    const auto id = store.add(r, history::recording_of(log, {a.output}, a.device));
    fmt::print("added session {} of {} to {}\n", id, a.device, a.store);
  }
  std::fflush(stdout);
  return {log, r};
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
  if (!a.store.empty()) {
    if (a.device.empty()) throw CLI::RequiredError("--device (with --store)");
    // Opened now, so a store that cannot take the session refuses before the recording.
    history::Store(a.store, history::Store::Access::kReadWrite);
  }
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

// The read loop: until the recorder meets a stop condition or Enter is pressed; the display
// redrawn every 0.1 s, or without one, each new pose announced.
class Front {
 public:
  Front(capture::Recorder& rec, bool show, bool enter_ends, bool quiet, view::LiveServer* server)
      : rec_(rec), show_(show), enter_ends_(enter_ends), quiet_(quiet), server_(server) {
    if (server_) url_ = server_->url();
  }

  capture::RecordEnd read_until_end() {
    double next_draw = 0;
    while (true) {
      const auto end = rec_.poll();
      announce();
      if (end) return *end;
      if (enter_ends_ && enter_pressed()) return capture::RecordEnd::kStopped;
      if ((show_ || server_) && rec_.wall_s() >= next_draw) {
        const capture::RecorderState st = rec_.state();
        if (show_) draw(render(st, enter_ends_, url_));
        if (server_) server_->publish(view::to_json(view::ViewState(st)));
        next_draw = rec_.wall_s() + 0.1;
      }
    }
  }

  void finish(capture::RecordEnd end) {
    rec_.finish(end);
    announce();
    if (show_) draw(render(rec_.state(), enter_ends_, url_));
  }

 private:
  void announce() {
    const capture::LiveSession& s = rec_.session();
    if (show_ || s.poses().size() <= announced_) return;
    announced_ = s.poses().size();
    note(quiet_, fmt::format("pose {} at {:.1f} s, coverage {} of {} cells", announced_,
                             s.elapsed_s(), s.cells_covered(), capture::kCoverageCells));
  }

  capture::Recorder& rec_;
  const bool show_, enter_ends_, quiet_;
  view::LiveServer* server_;
  std::string url_;
  std::size_t announced_ = 0;
};

// What was received and saved, and what the protocol still misses.
void print_summary(const capture::RecorderState& s, capture::RecordEnd end, bool show) {
  std::string bad;
  if (s.bad_lines > 0) bad = fmt::format(" ({} bad, first: {})", s.bad_lines, s.first_bad_message);
  if (show) fmt::print("\x1b[?25h\n");
  fmt::print("record: ended: {}\n", capture::to_string(end));
  fmt::print("record: {} lines{}, {} samples over {:.1f} s, saved to {}\n", s.lines_saved, bad,
             s.samples, s.recorded_s, s.output);
  fmt::print("record: {} poses, coverage {} of {} cells{}\n", s.poses, s.cells_covered,
             capture::kCoverageCells,
             s.has_gyro ? fmt::format(", rotation about x/y/z {:.0f}/{:.0f}/{:.0f} deg",
                                      s.rotation_deg[0], s.rotation_deg[1], s.rotation_deg[2])
                        : std::string());
  if (s.dropped_tail_bytes > 0)
    fmt::print(
        "record: the last {} bytes, a line still arriving when recording stopped, are not "
        "saved\n",
        s.dropped_tail_bytes);
  if (s.completion.complete)
    fmt::print("record: protocol complete\n");
  else
    fmt::print("record: protocol incomplete; missing: {}\n", fmt::join(s.completion.missing, "; "));
  std::fflush(stdout);
}

// The page's last states: the recording's end, then the calibration and its report; the page
// then stays until Ctrl-C.
void show_end(view::LiveServer& server, view::ViewState v, const std::string& cal_path,
              const Calibrated& c) {
  v.calibration_path = cal_path;
  v.calibration = c.result.calibration;
  server.set_report(report::render_html(report::calibration_report(c.log, c.result, {})));
  v.report = true;
  server.publish(view::to_json(v));
  g_interrupted = false;
  serve_until(server, g_interrupted);
}

void run(const RecordArgs& a) {
  check_args(a);
  const std::string cal_path =
      a.calibration.empty() ? default_calibration_path(a.output) : a.calibration;
  capture::RecorderOptions ro;
  ro.timeout_s = parse_duration_s(a.timeout);
  ro.session = session_options(a);
  ro.parser.read = a.read;
  ro.stop_when_complete = a.until_complete;
  ro.interrupt = &g_interrupted;

  // Before the port and the file: an address refused or in use leaves nothing behind.
  const std::unique_ptr<view::LiveServer> server = start_view(a.view);
  capture::FdReader src =
      a.use_stdin ? capture::stdin_reader() : capture::open_serial_port(a.port, a.baud);
  capture::Recorder rec(src, a.output, ro);

  const bool enter_ends = !a.until_complete && !a.use_stdin && ::isatty(STDIN_FILENO);
  const bool show = a.display == "always" ||
                    (a.display == "auto" && !a.until_complete && ::isatty(STDOUT_FILENO));
  const TerminalGuard terminal(show, enter_ends);
  if (show) {
    const char* s = "\x1b[?25l\x1b[2J";
    capture::write_all(STDOUT_FILENO, s, std::strlen(s), "stdout");
  }

  Front front(rec, show, enter_ends, a.quiet, server.get());
  const capture::RecordEnd end = front.read_until_end();
  front.finish(end);
  const capture::RecorderState state = rec.state();
  print_summary(state, end, show);
  view::ViewState ended(state, true, std::string(capture::to_string(end)));
  if (server) server->publish(view::to_json(ended));

  if (!state.completion.complete && end != capture::RecordEnd::kStopped)
    throw DataError(fmt::format(
        "the recording ended before the protocol was complete (missing: {}); all {} lines "
        "received are in {}; `plumb calibrate {}` tries anyway",
        fmt::join(state.completion.missing, "; "), state.lines_saved, a.output, a.output));
  const Calibrated c = calibrate_recording(a, cal_path);
  if (server) show_end(*server, ended, cal_path, c);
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
  auto* store =
      sub->add_option("--store", a->store, "Add the calibrated session to this calibration store");
  sub->add_option("--device", a->device, "The device the session is of (with --store)")
      ->needs(store);
  add_view_flags(*sub, a->view);
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
