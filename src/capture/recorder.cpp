#include "plumb/capture/recorder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "plumb/core/error.hpp"

namespace plumb::capture {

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

namespace {

std::string lines_phrase(std::uint64_t n) {
  return n == 1 ? std::string("the 1 line before is") : fmt::format("the {} lines before are", n);
}

}  // namespace

bool RecorderOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (!(timeout_s >= 0)) return bad("timeout_s must not be negative");
  if (max_line_bytes < 1) return bad("max_line_bytes must be at least 1");
  if (!(finish_line_s >= 0)) return bad("finish_line_s must not be negative");
  if (read_timeout_ms < 0) return bad("read_timeout_ms must not be negative");
  return session.IsValid(error) && parser.IsValid(error);
}

std::string_view to_string(RecordEnd end) {
  switch (end) {
    case RecordEnd::kComplete:
      return "the protocol is complete";
    case RecordEnd::kClosed:
      return "end of input (the stream closed)";
    case RecordEnd::kStopped:
      return "Enter pressed";
    case RecordEnd::kTimeout:
      return "timeout";
    case RecordEnd::kInterrupted:
      return "interrupted";
  }
  return "?";
}

Recorder::Recorder(FdReader& source, std::string output, RecorderOptions options)
    : src_(source),
      output_(std::move(output)),
      options_((require_valid(options, "recorder options"), std::move(options))),
      parser_(options_.parser),
      session_(options_.session),
      buf_(std::size_t{1} << 16) {
  out_ = ::open(output_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out_ < 0)
    throw InputError(fmt::format("{}: cannot create: {}", output_, std::strerror(errno)));
  t0_ = std::chrono::steady_clock::now();
}

Recorder::~Recorder() {
  if (out_ >= 0) ::close(out_);
}

double Recorder::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

std::optional<RecordEnd> Recorder::poll() {
  const ReadResult r = src_.read_some(buf_.data(), buf_.size(), options_.read_timeout_ms);
  if (r.status == ReadStatus::kData) take_chunk(std::string_view(buf_.data(), r.bytes));
  if (options_.stop_when_complete && session_.complete()) return RecordEnd::kComplete;
  if (r.status == ReadStatus::kClosed) return RecordEnd::kClosed;
  if (options_.interrupt != nullptr && options_.interrupt->load()) return RecordEnd::kInterrupted;
  if (options_.timeout_s > 0 && wall_s() >= options_.timeout_s) return RecordEnd::kTimeout;
  return std::nullopt;
}

void Recorder::save(std::string_view bytes) {
  if (bytes.empty()) return;
  write_all(out_, bytes.data(), bytes.size(), output_);
  saved_newlines_ += static_cast<std::uint64_t>(std::count(bytes.begin(), bytes.end(), '\n'));
  saved_partial_ = bytes.back() != '\n';
}

// One chunk read: its whole lines saved, then split into lines, parsed, fed to the session.
void Recorder::take_chunk(std::string_view chunk) {
  const std::size_t nl = chunk.rfind('\n');
  if (nl != std::string_view::npos) {
    raw_tail_.append(chunk.substr(0, nl + 1));
    save(raw_tail_);
    raw_tail_.assign(chunk.substr(nl + 1));
  } else {
    raw_tail_.append(chunk);
  }
  // The unfinished line is held until it ends: bounded, so a stream without newlines cannot
  // fill memory; the whole lines before it stay saved.
  if (raw_tail_.size() > options_.max_line_bytes)
    throw InputError(fmt::format(
        "{}: more than {} bytes without a line end: not a text stream of samples ({} saved in "
        "{})",
        src_.name(), options_.max_line_bytes, lines_phrase(lines_saved()), output_));
  parse(chunk);
  consume();
}

void Recorder::parse(std::string_view bytes) {
  splitter_.feed(bytes, lines_);
  for (const auto& l : lines_) parser_.add_line(l, samples_);
  lines_.clear();
}

// The parsed samples into the session; the stream's layout checked once it is known.
void Recorder::consume() {
  for (const auto& s : samples_) {
    const bool g = s.gyro_raw.allFinite();
    session_.add(s.t_s, s.accel_raw, g ? &s.gyro_raw : nullptr);
    mag_.add(s.mag_raw);
  }
  mag_fit_.update(mag_);  // by a ratio of readings: a few dozen fits in a long recording
  samples_.clear();
  if (!parser_.layout_error().empty())
    throw InputError(fmt::format("{}: {}", src_.name(), parser_.layout_error()));
  if (const auto& L = parser_.layout()) {
    if (!L->has(io::Role::kAx))
      throw InputError(fmt::format("{}: no accelerometer columns in the stream ({})", src_.name(),
                                   fmt::join(L->names, ",")));
    if (!L->has(io::Role::kTime) && !options_.parser.read.rate_hz && !L->preamble_rate_hz)
      throw InputError(
          fmt::format("{}: the stream has no time column; pass --rate HZ", src_.name()));
  }
}

// The line half received when the recording stopped, read to its end so that a
// recalibration of the file sees what the session saw; dropped when it does not end in time.
void Recorder::read_last_line() {
  const double until = wall_s() + options_.finish_line_s;
  while (wall_s() < until) {
    const ReadResult r = src_.read_some(buf_.data(), buf_.size(), options_.read_timeout_ms);
    if (r.status == ReadStatus::kClosed) break;
    if (r.status != ReadStatus::kData) continue;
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

void Recorder::finish(RecordEnd end) {
  if (end != RecordEnd::kClosed && !raw_tail_.empty()) read_last_line();
  save(raw_tail_);
  raw_tail_.clear();
  if (auto last = splitter_.finish(); last && end == RecordEnd::kClosed)
    parser_.add_line(*last, samples_);
  parser_.finish(samples_);
  consume();
  ::fsync(out_);
}

RecorderState Recorder::state() const {
  RecorderState st = snapshot(session_);
  st.source = src_.name();
  st.output = output_;
  st.wall_s = wall_s();
  st.lines_saved = lines_saved();
  st.lines_read = parser_.lines();
  st.bad_lines = parser_.bad_lines();
  st.first_bad_message = parser_.first_bad_message();
  st.samples = parser_.samples();
  st.layout_known = parser_.layout().has_value();
  st.dropped_tail_bytes = dropped_tail_.size();
  st.mag_points = mag_.points();
  st.mag_samples = mag_.seen();
  st.mag_ellipsoid = mag_fit_.ellipsoid();
  st.mag_fit_message = mag_fit_.message();
  return st;
}

}  // namespace plumb::capture
