// plumb track: keep a calibration true in operation. An error-state Kalman filter over a log
// or a live stream (track/tracker.hpp) tracks the orientation and the biases the calibration
// left; writes them per sample (-o) and the calibration with the tracked biases.

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/io/atomic_file.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/report/track_report.hpp"
#include "plumb/track/track_stream.hpp"
#include "report_output.hpp"

namespace plumb::cli {
namespace {

// Ctrl-C ends a live stream: the filter finishes and the outputs are written.
std::atomic<bool> g_stop{false};

struct TrackArgs {
  LogArgs log;
  std::string calibration, output, noise, updated;
  ReportOutput report;
  std::optional<double> gyro_walk;  // overrides --noise
  std::string port;
  int baud = 115200;
  bool use_stdin = false, no_mag = false, progress = false, quiet = false;
  std::size_t every = 1;
  track::TrackOptions options;  // the flags bind to it
};

// The CSV sink: rows buffered and written through an AtomicFile (whole or not at all).
class CsvOut {
 public:
  CsvOut(const std::string& path, const std::vector<std::string>& inputs, bool with_mag)
      : with_mag_(with_mag) {
    if (path.empty()) return;
    file_ = std::make_unique<io::AtomicFile>(path, inputs);
    buf_ = track::csv_header(with_mag);
  }
  void add(const track::TrackState& s) {
    if (!file_) return;
    track::append_csv_row(buf_, s, with_mag_);
    if (buf_.size() > (1u << 20)) flush();
  }
  void commit() {
    if (!file_) return;
    flush();
    file_->commit();
  }

 private:
  void flush() {
    file_->write(buf_);
    buf_.clear();
  }
  std::unique_ptr<io::AtomicFile> file_;
  std::string buf_;
  bool with_mag_;
};

track::Progress progress_bar(bool show) {
  if (!show) return {};
  const auto t0 = std::chrono::steady_clock::now();
  return [t0, last = -1](std::uint64_t done, std::uint64_t total) mutable {
    if (total == 0) return;
    const int pct =
        static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total));
    if (pct == last) return;
    last = pct;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\rtracking [%-25s] %3d%% %.0f/%.0f MB %.1f s",
                 std::string(pct / 4, '#').c_str(), pct, static_cast<double>(done) / 1e6,
                 static_cast<double>(total) / 1e6, el);
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

std::string axes(unsigned bits) {
  std::string s;
  for (int i = 0; i < 3; ++i)
    if (bits & (1u << i)) s += "xyz"[i];
  return s.empty() ? "none" : s;
}

void print_result(const track::TrackResult& r) {
  const auto& s = r.final_state;
  fmt::print("plumb {} track\n", PLUMB_VERSION);
  fmt::print("samples:  {} ({:.1f} s), {} blocks, {} still; {} updates down-weighted{}\n",
             r.samples, s.t_s - r.start_t_s, r.blocks, r.still_blocks, r.downweighted,
             r.used_magnetometer ? fmt::format("; {} magnetometer samples", r.mag_samples) : "");
  fmt::print("gyro bias  [deg/s]:  {:+.5f} {:+.5f} {:+.5f}  +- {:.5f} {:.5f} {:.5f}\n",
             s.gyro_bias[0] * kDegPerRad, s.gyro_bias[1] * kDegPerRad, s.gyro_bias[2] * kDegPerRad,
             s.gyro_bias_sigma[0] * kDegPerRad, s.gyro_bias_sigma[1] * kDegPerRad,
             s.gyro_bias_sigma[2] * kDegPerRad);
  fmt::print("accel bias [m/s^2]:  {:+.5f} {:+.5f} {:+.5f}  +- {:.5f} {:.5f} {:.5f}\n",
             s.accel_bias[0], s.accel_bias[1], s.accel_bias[2], s.accel_bias_sigma[0],
             s.accel_bias_sigma[1], s.accel_bias_sigma[2]);
  fmt::print("observed: gyro {} (now {}), accel {} (now {})\n", axes(r.observed_ever),
             axes(s.observed), axes(r.observed_ever >> 3), axes(s.observed >> 3));
  if (r.gyro_temperature) {
    const auto& l = *r.gyro_temperature;
    fmt::print(
        "gyro bias vs temperature [deg/s/K] at {:.2f} C (span {:.1f} K): {:+.3e} {:+.3e} "
        "{:+.3e}\n",
        l.reference_temp_c, l.temp_span_c, l.slope[0] * kDegPerRad, l.slope[1] * kDegPerRad,
        l.slope[2] * kDegPerRad);
  }
}

void run(const TrackArgs& a) {
  const bool live = a.use_stdin || !a.port.empty();
  if (live && (!a.log.log.empty() || a.log.is_split()))
    throw CLI::ValidationError("--stdin/--port", "read a log or a stream, not both");
  if (a.use_stdin && !a.port.empty())
    throw CLI::ValidationError("--stdin", "give --stdin or --port, not both");
  if (!live) a.log.check_one_source();
  track::TrackOptions o = a.options;
  if (a.no_mag) o.use_magnetometer = false;
  if (!a.noise.empty()) o.set_noise(formats::read_kalibr_noise(a.noise).noise);
  if (a.gyro_walk) o.gyro_random_walk = *a.gyro_walk;
  const models::ImuCalibration cal = io::read_calibration(a.calibration);
  std::vector<std::string> inputs = a.log.inputs();
  inputs.push_back(a.calibration);
  if (!a.noise.empty()) inputs.push_back(a.noise);
  if (a.use_stdin) inputs.emplace_back(io::kStdStream);
  if (!a.port.empty()) inputs.push_back(a.port);
  std::vector<io::OutputPath> outputs;
  if (!a.output.empty()) outputs.push_back({"the track", a.output});
  if (!a.updated.empty()) outputs.push_back({"the updated calibration", a.updated});
  if (a.report.wanted()) outputs.push_back({"the report", a.report.path()});
  check_files(inputs, outputs);
  const bool with_mag =
      o.use_magnetometer && cal.magnetometer && cal.magnetometer->model.aligned_to_accelerometer;
  CsvOut csv(a.output, inputs, with_mag);
  auto report_file = a.report.open(inputs);
  report::TrackTraces traces;
  auto sink = [&](const track::TrackState& s) {
    csv.add(s);
    if (report_file) traces.add(s);
  };
  track::TrackResult r;
  if (live) {
    capture::LineParserOptions po;
    po.read = a.log.read;
    capture::FdReader src =
        a.use_stdin ? capture::stdin_reader() : capture::open_serial_port(a.port, a.baud);
    std::signal(SIGINT, [](int) { g_stop.store(true); });
    r = track::track_live(src, po, cal, o, a.every, sink, &g_stop);
  } else {
    auto rows = a.log.is_split() ? io::open_rows(a.log.split, a.log.read)
                                 : io::open_rows(a.log.log, a.log.read);
    const bool show = !a.quiet && (a.progress || isatty(STDERR_FILENO));
    r = track::track_rows(*rows, a.log.read, cal, o, a.every, sink, progress_bar(show));
  }
  for (const auto& w : r.warnings) note(a.quiet, "warning: " + w);
  if (!a.quiet) print_result(r);
  csv.commit();
  if (!a.output.empty())
    note(a.quiet, fmt::format("wrote {} (state every {} samples)", a.output, a.every));
  if (!a.updated.empty()) {
    io::write_calibration(track::updated_calibration(cal, r), a.updated, inputs);
    note(a.quiet, fmt::format("wrote {} (the calibration with the tracked biases)", a.updated));
  }
  if (report_file) {
    report::ReportOptions ro;
    ro.command = command_line();
    const std::string source = live ? (a.use_stdin ? std::string("stdin") : a.port)
                                    : (a.log.is_split() ? a.log.split.accel : a.log.log);
    a.report.write(std::move(report_file), report::track_report(r, traces, source, ro), a.quiet);
  }
}

}  // namespace

void add_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  auto* sub = app.add_subcommand(
      "track", "Track the biases a calibration leaves with a Kalman filter over a log or stream");
  a->log.add_to(*sub);
  sub->add_option("-c,--calibration", a->calibration, "Calibration to keep true (plumb YAML)")
      ->required();
  sub->add_option("-o,--output", a->output,
                  "Per-sample CSV: time, quaternion, biases and their 1-sigma");
  sub->add_option("--update-calibration", a->updated,
                  "Write the calibration with the biases (and temperature line) tracked");
  a->report.add_to(*sub);
  sub->add_option("--noise", a->noise, "Noise figures: a Kalibr imu.yaml (plumb noise -o)");
  sub->add_option("--every", a->every, "Write every N-th sample's state")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 40));
  sub->add_option("--block", a->options.block_s, "Covariance and update period of the filter [s]")
      ->capture_default_str()
      ->check(positive());
  sub->add_option("--gyro-walk", a->gyro_walk,
                  "Gyroscope bias random walk [rad/s^2/sqrt(Hz)] (overrides --noise)")
      ->check(non_negative());
  sub->add_flag("--no-mag", a->no_mag, "Leave the magnetometer out");
  sub->add_option("--port", a->port, "Serial port to read live (e.g. /dev/ttyACM0)");
  sub->add_option("--baud", a->baud, "Baud rate")->capture_default_str();
  sub->add_flag("--stdin", a->use_stdin, "Read the stream from standard input");
  sub->add_flag("--progress", a->progress, "Show progress even when stderr is not a terminal");
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing but errors");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
