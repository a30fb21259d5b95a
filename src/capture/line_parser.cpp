#include "plumb/capture/line_parser.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "plumb/core/error.hpp"

namespace plumb::capture {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

void LineSplitter::feed(std::string_view bytes, std::vector<std::string>& lines) {
  bytes_ += bytes.size();
  auto emit = [&] {
    if (at_start_ && partial_.starts_with("\xEF\xBB\xBF")) partial_.erase(0, 3);
    at_start_ = false;
    lines.push_back(std::move(partial_));
    partial_.clear();
  };
  for (char c : bytes) {
    if (c == '\n') {
      if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
      emit();
      continue;
    }
    partial_.push_back(c);
    if (partial_.size() >= max_line_) emit();
  }
}

std::optional<std::string> LineSplitter::finish() {
  if (partial_.empty()) return std::nullopt;
  if (at_start_ && partial_.starts_with("\xEF\xBB\xBF")) partial_.erase(0, 3);
  at_start_ = false;
  if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
  std::optional<std::string> out(std::move(partial_));
  partial_.clear();
  return out;
}

bool LineParserOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (layout_lines < 2) return bad("layout_lines must be at least 2");
  if (max_layout_lines < layout_lines) return bad("max_layout_lines must be >= layout_lines");
  if (read.rate_hz && !(*read.rate_hz > 0)) return bad("the rate must be positive");
  return true;
}

LineParser::LineParser(LineParserOptions options) : options_(std::move(options)) {
  require_valid(options_, "line parser options");
  next_attempt_ = options_.layout_lines;
}

void LineParser::bad(std::uint64_t number, const std::string& why) {
  if (bad_++ == 0) first_bad_ = fmt::format("line {}: {}", number, why);
}

void LineParser::add_line(std::string_view line, std::vector<LiveSample>& out) {
  const std::uint64_t number = ++line_number_;
  const std::string_view t = trim(line);
  if (layout_) {
    if (t.empty() || io::is_comment_line(t)) return;
    parse(number, t, out);
    return;
  }
  if (!layout_error_.empty()) {
    if (!t.empty() && !io::is_comment_line(t)) bad(number, "no layout: " + layout_error_);
    return;
  }
  if (io::looks_binary(t)) {
    // Held as a blank line so the line numbers LogReader reports stay the stream's.
    bad(number, "binary data where a text line was expected");
    held_.push_back({number, std::string()});
    return;
  }
  held_.push_back({number, std::string(t)});
  if (!t.empty() && !io::is_comment_line(t)) ++held_content_;
  if (held_content_ >= next_attempt_ && try_decide(false)) {
    replay_held(out);
  }
}

void LineParser::finish(std::vector<LiveSample>& out) {
  if (layout_ || !layout_error_.empty() || held_content_ == 0) return;
  if (!try_decide(true)) return;
  replay_held(out);
}

void LineParser::replay_held(std::vector<LiveSample>& out) {
  // The lines held while the layout was undecided: headers counted, data parsed.
  std::vector<Held> held = std::move(held_);
  held_.clear();
  for (const auto& h : held) {
    if (h.text.empty() || io::is_comment_line(h.text)) continue;
    if (h.number < layout_->first_data_line)
      ++header_lines_;
    else
      parse(h.number, h.text, out);
  }
}

bool LineParser::try_decide(bool final) {
  // LogReader decides layouts for files; the held lines become one (an unnamed temporary
  // file, read through /dev/fd), so the stream's layout is the very one the saved stream
  // will be read with later.
  std::unique_ptr<std::FILE, FileCloser> tmp(std::tmpfile());
  if (!tmp)
    throw InputError(fmt::format("cannot create a temporary file: {}", std::strerror(errno)));
  for (const auto& h : held_) {
    std::fwrite(h.text.data(), 1, h.text.size(), tmp.get());
    std::fputc('\n', tmp.get());
  }
  std::fflush(tmp.get());
  std::rewind(tmp.get());
  const std::string path = fmt::format("/dev/fd/{}", fileno(tmp.get()));
  try {
    io::LogReader reader(path, options_.read);
    layout_ = reader.layout();
  } catch (const InputError& e) {
    if (!final && held_content_ < options_.max_layout_lines) {
      next_attempt_ = std::min(2 * next_attempt_, options_.max_layout_lines);
      return false;
    }
    std::string msg = e.what();
    if (msg.starts_with(path)) msg = "line" + msg.substr(path.size());
    if (msg.starts_with("line: ")) msg = msg.substr(6);
    layout_error_ = msg;
    return false;
  }
  if (layout_->has(io::Role::kTime) && layout_->time_units) {
    time_scale_ = seconds_per(*layout_->time_units);
  } else if (options_.read.rate_hz) {
    rate_hz_ = *options_.read.rate_hz;
  } else if (layout_->preamble_rate_hz) {
    rate_hz_ = *layout_->preamble_rate_hz;
  }
  return true;
}

void LineParser::parse(std::uint64_t number, std::string_view text, std::vector<LiveSample>& out) {
  const io::Layout& L = *layout_;
  io::split_fields(text, L.delimiter, fields_);
  if (fields_.size() != L.roles.size()) {
    bad(number, fmt::format("expected {} fields, found {}", L.roles.size(), fields_.size()));
    return;
  }
  LiveSample s;
  s.line = number;
  double v[io::kNumRoles];
  for (double& x : v) x = kNaN;
  for (std::size_t i = 0; i < L.roles.size(); ++i) {
    const io::Role r = L.roles[i];
    if (r == io::Role::kNone) continue;
    if (!io::parse_double(fields_[i], v[static_cast<int>(r)])) {
      bad(number, fields_[i].empty() ? fmt::format("column '{}': empty field", L.names[i])
                                     : fmt::format("column '{}': not a number: \"{}\"", L.names[i],
                                                   fields_[i].substr(0, 40)));
      return;
    }
    if (r != io::Role::kTime && std::abs(v[static_cast<int>(r)]) > io::kMaxReading) {
      bad(number, fmt::format("column '{}': beyond float range: \"{}\"", L.names[i],
                              fields_[i].substr(0, 40)));
      return;
    }
  }
  auto at = [&](io::Role r) { return v[static_cast<int>(r)]; };
  if (L.has(io::Role::kTime)) {
    s.t_s = at(io::Role::kTime) * time_scale_;
  } else if (rate_hz_ > 0) {
    s.t_s = static_cast<double>(samples_) / rate_hz_;
  } else {
    s.t_s = kNaN;
  }
  if (L.has(io::Role::kTime)) {
    if (!(s.t_s > last_t_s_)) {
      ++reversals_;
      bad(number, fmt::format("time {:g} does not follow {:g} (the device reset?)",
                              at(io::Role::kTime), last_t_s_ / time_scale_));
      return;
    }
    last_t_s_ = s.t_s;
  }
  s.accel_raw = {at(io::Role::kAx), at(io::Role::kAy), at(io::Role::kAz)};
  s.gyro_raw = {at(io::Role::kGx), at(io::Role::kGy), at(io::Role::kGz)};
  s.mag_raw = {at(io::Role::kMx), at(io::Role::kMy), at(io::Role::kMz)};
  s.temp_c = at(io::Role::kTemp);
  ++samples_;
  out.push_back(s);
}

}  // namespace plumb::capture
