#include "plumb/io/log_reader.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/io/number_text.hpp"

namespace plumb::io {
namespace {

constexpr std::size_t kSampleLines = 256;
constexpr std::size_t kFirstChunkBytes = 1 << 16;  // the sample's lines, in most logs
constexpr std::size_t kChunkBytes = 1 << 20;

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_blank(s.front()) || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (is_blank(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Lower-case alphanumerics only: "Acc_X [g]" -> "accxg".
std::string squash(std::string_view s) {
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) out.push_back(static_cast<char>(std::tolower(u)));
  }
  return out;
}

// Names without units: the role a squashed header name stands for.
std::optional<Role> exact_role(const std::string& n) {
  static const std::map<std::string, Role> kNames = [] {
    std::map<std::string, Role> m;
    for (const char* s : {"t", "time", "timestamp", "stamp", "sec", "seconds", "timesec",
                          "timestamps", "tstamp", "unixtime", "epoch"})
      m[s] = Role::kTime;
    const char* acc[] = {"a",      "acc",    "accel",  "accelerometer", "acceleration",
                         "linacc", "accraw", "rawacc", "imua",          "f",
                         "sf"};
    const char* gyr[] = {"g",    "gyr",     "gyro",    "gyroscope",       "w",   "omega", "angvel",
                         "rate", "gyroraw", "rawgyro", "angularvelocity", "imuw"};
    const char* mag[] = {"m",      "mag",    "magn", "magnetometer", "compass", "field",
                         "magraw", "rawmag", "h"};
    const Role ax[] = {Role::kAx, Role::kAy, Role::kAz};
    const Role gx[] = {Role::kGx, Role::kGy, Role::kGz};
    const Role mx[] = {Role::kMx, Role::kMy, Role::kMz};
    const char axes[] = {'x', 'y', 'z'};
    for (int i = 0; i < 3; ++i) {
      for (const char* p : acc) {
        m[std::string(p) + axes[i]] = ax[i];
        m[std::string(1, axes[i]) + p] = ax[i];
      }
      for (const char* p : gyr) {
        m[std::string(p) + axes[i]] = gx[i];
        m[std::string(1, axes[i]) + p] = gx[i];
      }
      for (const char* p : mag) {
        m[std::string(p) + axes[i]] = mx[i];
        m[std::string(1, axes[i]) + p] = mx[i];
      }
    }
    for (const char* s : {"temp", "temperature", "tmp", "dietemp", "imutemp", "thermometer"})
      m[s] = Role::kTemp;
    return m;
  }();
  auto it = kNames.find(n);
  if (it == kNames.end()) return std::nullopt;
  return it->second;
}

// Unit suffixes a header name may carry, longest first so "ms2" wins over "s".
constexpr std::string_view kUnitSuffixes[] = {
    "counts", "gauss", "mps2", "degs", "rads", "ms2", "dps", "lsb", "raw", "deg",
    "rad",    "ut",    "nt",   "ms",   "us",   "ns",  "g",   "s",   "c"};

}  // namespace

std::string_view role_name(Role r) {
  static constexpr std::string_view kNames[] = {"t",  "ax", "ay", "az", "gx",   "gy",
                                                "gz", "mx", "my", "mz", "temp", "-"};
  return kNames[static_cast<int>(r)];
}

std::optional<Role> parse_role(std::string_view s) {
  const std::string q = squash(s);
  if (q.empty() || s == "-" || s == "_" || q == "skip" || q == "none") return Role::kNone;
  for (int i = 0; i < kNumRoles; ++i)
    if (q == role_name(static_cast<Role>(i))) return static_cast<Role>(i);
  if (auto r = exact_role(q)) return r;
  return std::nullopt;
}

bool ReadOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (rate_hz && !(*rate_hz > 0 && *rate_hz <= 1e6))
    return fail(fmt::format("the rate must be in (0, 1e6] Hz, not {:g}", *rate_hz));
  if (max_line_bytes < 64) return fail("the longest line accepted must be at least 64 bytes");
  return true;
}

std::vector<Role> parse_columns(std::string_view list) {
  std::vector<Role> roles;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string_view name = list.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const auto r = parse_role(name);
    if (!r)
      throw InputError(fmt::format(
          "unknown column role '{}' (roles: t, ax, ay, az, gx, gy, gz, mx, my, mz, temp, -)",
          name));
    roles.push_back(*r);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return roles;
}

HeaderGuess guess_role(std::string_view header_name) {
  // A unit in brackets ("ax [m/s^2]", "t(ms)") is taken apart first.
  std::string_view name = header_name;
  std::string unit;
  if (auto open = name.find_first_of("[("); open != std::string_view::npos) {
    auto close = name.find_first_of("])", open);
    unit =
        squash(name.substr(open + 1, close == std::string_view::npos ? close : close - open - 1));
    name = name.substr(0, open);
  }
  const std::string q = squash(name);
  if (auto r = exact_role(q)) return {*r, unit};
  for (std::string_view suffix : kUnitSuffixes) {
    if (q.size() > suffix.size() &&
        q.compare(q.size() - suffix.size(), suffix.size(), suffix) == 0) {
      if (auto r = exact_role(q.substr(0, q.size() - suffix.size())))
        return {*r, unit.empty() ? std::string(suffix) : unit};
    }
  }
  return {Role::kNone, unit};
}

int Layout::column_of(Role r) const {
  for (std::size_t i = 0; i < roles.size(); ++i)
    if (roles[i] == r) return static_cast<int>(i);
  return -1;
}

void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& out) {
  out.clear();
  if (delimiter == ' ') {
    std::size_t i = 0;
    const std::size_t n = line.size();
    while (i < n) {
      while (i < n && (is_blank(line[i]) || line[i] == '\r')) ++i;
      if (i >= n) break;
      std::size_t j = i;
      while (j < n && !is_blank(line[j]) && line[j] != '\r') ++j;
      out.push_back(line.substr(i, j - i));
      i = j;
    }
    return;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = line.find(delimiter, start);
    if (pos == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return;
    }
    out.push_back(trim(line.substr(start, pos - start)));
    start = pos + 1;
  }
}

bool parse_double(std::string_view field, double& value) {
  if (field.empty()) return false;
  const char* first = field.data();
  const char* last = first + field.size();
  if (*first == '+') ++first;  // fast_float rejects a leading '+', which loggers do write
  const auto res = fast_float::from_chars(first, last, value);
  return res.ec == std::errc() && res.ptr == last && std::isfinite(value);
}

namespace {

// `1,5` or `-0,25`: digits, one comma, digits (a locale's decimal separator).
bool looks_like_decimal_comma(std::string_view f) {
  if (!f.empty() && (f.front() == '-' || f.front() == '+')) f.remove_prefix(1);
  const auto comma = f.find(',');
  if (comma == 0 || comma == std::string_view::npos || comma + 1 == f.size()) return false;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (i != comma && !(f[i] >= '0' && f[i] <= '9')) return false;
  return true;
}

}  // namespace

LogReader::LogReader(std::string path, ReadOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  require_valid(options_, path_);
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec))
    throw InputError(fmt::format("{}: is a directory, not a log file", path_));
  file_ = std::fopen(path_.c_str(), "rb");
  if (file_ == nullptr)
    throw InputError(fmt::format("{}: cannot open: {}", path_, std::strerror(errno)));
  if (std::fseek(file_, 0, SEEK_END) == 0) {
    const long size = std::ftell(file_);
    file_size_ = size > 0 ? static_cast<std::uint64_t>(size) : 0;
    std::fseek(file_, 0, SEEK_SET);
  }
  // A small file gets a buffer its size (the live parser opens one per layout attempt); a
  // large one, or one of unknown size, starts with what the layout's sample needs: a reader
  // opened only to look at the layout reads no more (fresh pages cost a fault each, tens of
  // microseconds in a virtual machine).
  grow_buffer(file_size_ > 0 ? std::clamp<std::size_t>(file_size_ + 1, 4096, kFirstChunkBytes)
                             : kFirstChunkBytes);
  try {
    detect_layout();
  } catch (...) {
    // A throwing constructor runs no destructor: without this every refused file kept its
    // descriptor open (found by fuzzing: the process ran out of descriptors; `plumb record`
    // opens a reader per layout attempt).
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

LogReader::~LogReader() {
  if (file_ != nullptr) std::fclose(file_);
}

void LogReader::fail(std::uint64_t line, const std::string& what, Remedy remedy) const {
  if (line == 0) throw InputError(fmt::format("{}: {}", path_, what), remedy);
  throw InputError(fmt::format("{}:{}: {}", path_, line, what), remedy);
}

void LogReader::grow_buffer(std::size_t size) {
  auto bigger = std::make_unique_for_overwrite<char[]>(size);
  if (end_ > 0) std::memcpy(bigger.get(), buffer_.get(), end_);
  buffer_ = std::move(bigger);
  capacity_ = size;
}

bool LogReader::read_line(std::string_view& out, std::uint64_t& number) {
  while (true) {
    const char* base = buffer_.get();
    const void* nl = std::memchr(base + begin_, '\n', end_ - begin_);
    if (nl != nullptr) {
      const auto pos = static_cast<std::size_t>(static_cast<const char*>(nl) - base);
      out = std::string_view(base + begin_, pos - begin_);
      bytes_consumed_ += pos + 1 - begin_;
      begin_ = pos + 1;
      break;
    }
    if (eof_) {
      if (begin_ == end_) return false;
      out = std::string_view(base + begin_, end_ - begin_);
      bytes_consumed_ += end_ - begin_;
      begin_ = end_;
      break;
    }
    // Move the partial line to the front and read more; grow for long lines up to the limit,
    // and to full chunks once past the first.
    if (begin_ > 0) {
      std::memmove(buffer_.get(), buffer_.get() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (end_ == capacity_) {
      if (capacity_ > options_.max_line_bytes)
        fail(line_number_ + 1,
             fmt::format("line longer than {} bytes: not a text log?", options_.max_line_bytes));
      grow_buffer(capacity_ * 2);
    } else if (capacity_ < kChunkBytes &&
               (file_size_ == 0 || bytes_consumed_ + capacity_ < file_size_)) {
      grow_buffer(kChunkBytes);
    }
    const std::size_t got = std::fread(buffer_.get() + end_, 1, capacity_ - end_, file_);
    end_ += got;
    if (got == 0) {
      if (std::ferror(file_)) fail(0, "read error");
      eof_ = true;
    }
  }
  ++line_number_;
  number = line_number_;
  if (number == 1 && out.size() >= 3 && std::memcmp(out.data(), "\xEF\xBB\xBF", 3) == 0)
    out.remove_prefix(3);  // UTF-8 byte-order mark
  if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
  if (out.size() > options_.max_line_bytes)
    fail(number,
         fmt::format("line longer than {} bytes: not a text log?", options_.max_line_bytes));
  return true;
}

bool is_comment_line(std::string_view t) {
  return !t.empty() && (t.front() == '#' || t.front() == '%' || t.starts_with("//"));
}

bool looks_binary(std::string_view t) {
#if defined(__SSE2__)
  // Sixteen bytes at a time: a byte below 0x20 other than the tab (this runs on every line).
  const __m128i limit = _mm_set1_epi8(0x1f), tab = _mm_set1_epi8('\t');
  while (t.size() >= 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t.data()));
    const __m128i control = _mm_cmpeq_epi8(_mm_min_epu8(x, limit), x);
    if (_mm_movemask_epi8(_mm_andnot_si128(_mm_cmpeq_epi8(x, tab), control)) != 0) return true;
    t.remove_prefix(16);
  }
#endif
  for (char c : t) {
    const auto u = static_cast<unsigned char>(c);
    if (u == 0 || (u < 0x20 && c != '\t')) return true;
  }
  return false;
}

namespace {

struct Shape {
  std::size_t fields = 0;
  std::vector<bool> numeric;
  bool operator==(const Shape&) const = default;
  bool operator<(const Shape& o) const {
    return fields != o.fields ? fields < o.fields : numeric < o.numeric;
  }
  [[nodiscard]] std::size_t numeric_count() const {
    return static_cast<std::size_t>(std::count(numeric.begin(), numeric.end(), true));
  }
};

Shape shape_of(std::string_view line, char delim, std::vector<std::string_view>& scratch) {
  split_fields(line, delim, scratch);
  Shape s;
  s.fields = scratch.size();
  s.numeric.resize(scratch.size());
  double v;
  for (std::size_t i = 0; i < scratch.size(); ++i) {
    // "nan" is numeric for the layout's sake, so a NaN row is reported as such later.
    const auto f = scratch[i];
    s.numeric[i] = parse_double(f, v) || squash(f) == "nan" || squash(f) == "inf" ||
                   squash(f) == "inf" || squash(f) == "infinity";
  }
  return s;
}

std::optional<double> preamble_rate(std::string_view line) {
  std::vector<std::string_view> parts;
  for (char d : {',', ':', '=', ';', '\t', ' '}) {
    split_fields(line, d, parts);
    if (parts.size() != 2) continue;
    const std::string key = squash(parts[0]);
    static const char* kKeys[] = {
        "fs", "rate", "samplerate", "samplingrate", "samplingfrequency", "frequency", "freq",
        "hz", "odr",  "ratehz",     "fshz",         "sampleratehz",      "datarate"};
    double v;
    if (std::find(std::begin(kKeys), std::end(kKeys), key) != std::end(kKeys) &&
        parse_double(parts[1], v) && v > 0)
      return v;
  }
  return std::nullopt;
}

std::optional<TimeUnits> units_from_step(double step) {
  // Plausible IMU rates are 10 Hz .. 5 kHz; in those bands the four units do not overlap.
  if (step >= 2e-4 && step <= 0.1) return TimeUnits::kSeconds;
  if (step >= 0.2 && step <= 100) return TimeUnits::kMilliseconds;
  if (step >= 200 && step <= 1e5) return TimeUnits::kMicroseconds;
  if (step >= 2e5 && step <= 1e8) return TimeUnits::kNanoseconds;
  return std::nullopt;
}

// Roles of a headerless log's numeric columns, from how many there are; none for a count that
// does not tell.
std::optional<std::vector<Role>> roles_for_count(std::size_t numeric_columns) {
  switch (numeric_columns) {
    case 3:
      return std::vector<Role>{Role::kAx, Role::kAy, Role::kAz};
    case 4:
      return std::vector<Role>{Role::kTime, Role::kAx, Role::kAy, Role::kAz};
    case 6:
      return std::vector<Role>{Role::kAx, Role::kAy, Role::kAz, Role::kGx, Role::kGy, Role::kGz};
    case 7:
      return std::vector<Role>{Role::kTime, Role::kAx, Role::kAy, Role::kAz,
                               Role::kGx,   Role::kGy, Role::kGz};
    case 9:
      return std::vector<Role>{Role::kAx, Role::kAy, Role::kAz, Role::kGx, Role::kGy,
                               Role::kGz, Role::kMx, Role::kMy, Role::kMz};
    case 10:
      return std::vector<Role>{Role::kTime, Role::kAx, Role::kAy, Role::kAz, Role::kGx,
                               Role::kGy,   Role::kGz, Role::kMx, Role::kMy, Role::kMz};
    default:
      return std::nullopt;
  }
}

// Roles from the header names: the first column that looks like a role takes it.
void roles_from_header(Layout& layout) {
  const std::size_t ncol = layout.roles.size();
  for (std::size_t i = 0; i < ncol; ++i) {
    if (layout.text_columns[i]) continue;
    const HeaderGuess g = guess_role(layout.names[i]);
    if (g.role == Role::kNone) continue;
    if (layout.has(g.role)) {
      layout.decisions.push_back(fmt::format("column '{}' also looks like '{}'; using the first",
                                             layout.names[i], role_name(g.role)));
      continue;
    }
    layout.roles[i] = g.role;
    layout.unit_hints[static_cast<int>(g.role)] = g.unit;
  }
  std::string mapped;
  for (std::size_t i = 0; i < ncol; ++i)
    if (layout.roles[i] != Role::kNone)
      mapped += fmt::format("{}{}={}", mapped.empty() ? "" : " ", layout.names[i],
                            role_name(layout.roles[i]));
  layout.decisions.push_back("columns from the header: " + (mapped.empty() ? "none" : mapped));
}

}  // namespace

void LogReader::detect_layout() {
  std::vector<Line> sample = sample_lines();
  const std::size_t d = find_data(sample);
  found_ = layout_;
  decide_roles_and_time(sample, d);

  std::size_t sampled_bytes = 0;
  for (std::size_t i = d; i < sample.size(); ++i) sampled_bytes += sample[i].text.size() + 1;
  const double per_row =
      static_cast<double>(sampled_bytes) / static_cast<double>(sample.size() - d);
  estimated_rows_ = static_cast<std::size_t>(1.05 * static_cast<double>(file_size_) / per_row) + 16;
  pending_.assign(std::make_move_iterator(sample.begin() + static_cast<std::ptrdiff_t>(d)),
                  std::make_move_iterator(sample.end()));
}

void LogReader::decide_roles_and_time(const std::vector<Line>& sample, std::size_t first_data) {
  assign_roles();
  decide_time_units(sample, first_data);
  plain_rows_ =
      std::find(layout_.roles.begin(), layout_.roles.end(), Role::kNone) == layout_.roles.end();
}

void LogReader::use_columns(std::vector<Role> roles, std::string decision) {
  PLUMB_ENSURE(pending_pos_ == 0, "use_columns before the first row only");
  options_.columns = std::move(roles);
  options_.columns_decision = std::move(decision);
  layout_ = found_;
  decide_roles_and_time(pending_, 0);
}

// The first kSampleLines text lines (blanks, comments and binary noise left out), which the
// layout is decided from; comments before them go to the preamble.
std::vector<LogReader::Line> LogReader::sample_lines() {
  std::vector<Line> sample;
  std::string_view text;
  std::uint64_t number = 0;
  while (sample.size() < kSampleLines && read_line(text, number)) {
    const std::string_view t = trim(text);
    if (t.empty()) continue;
    if (looks_binary(t)) {
      // A logger's garbage at connect: skipped and counted when the user asked for that.
      if (!options_.skip_bad_rows) fail(number, "binary data where a text line was expected");
      if (skipped_++ == 0)
        first_skip_ =
            fmt::format("{}:{}: binary data where a text line was expected", path_, number);
      continue;
    }
    if (is_comment_line(t)) {
      if (sample.empty()) layout_.preamble.emplace_back(t);
      continue;
    }
    sample.push_back({number, std::string(t)});
  }
  if (sample.empty()) fail(0, "empty file: no data rows");
  return sample;
}

// Where the data starts in the sample, and what comes before it: the delimiter, the header
// (names), the preamble (and a rate it gives), the text columns. Returns the index of the first
// data line in `sample`.
std::size_t LogReader::find_data(const std::vector<Line>& sample) {
  // Delimiter from the last sampled line, which is data in any log longer than its preamble.
  const std::string& probe = sample.back().text;
  // ';' before ',': a semicolon-separated file is one whose decimal separator is the comma.
  layout_.delimiter = probe.find(';') != std::string::npos   ? ';'
                      : probe.find(',') != std::string::npos ? ','
                                                             : ' ';
  std::vector<std::string_view> scratch;
  std::vector<Shape> shapes;
  shapes.reserve(sample.size());
  for (const auto& l : sample) shapes.push_back(shape_of(l.text, layout_.delimiter, scratch));

  // The data's shape: the one with the most numbers among shapes seen at least twice (a
  // preamble line like `Fs,100` carries fewer numbers than a data row), the most frequent
  // on a tie. The data starts at its first occurrence; a stray bad row later is the reader's.
  std::map<Shape, std::size_t> counts;
  for (const auto& s : shapes)
    if (s.numeric_count() > 0) ++counts[s];
  if (counts.empty()) {
    if (sample.size() == 1) fail(sample[0].number, "header only: no data rows");
    fail(sample.back().number, "no numeric data rows found");
  }
  const std::size_t min_count = shapes.size() >= 4 ? 2 : 1;
  const Shape* data_ptr = nullptr;
  for (const auto& [shape, count] : counts) {
    if (count < min_count) continue;
    if (data_ptr == nullptr || shape.numeric_count() > data_ptr->numeric_count() ||
        (shape.numeric_count() == data_ptr->numeric_count() && count > counts[*data_ptr]))
      data_ptr = &shape;
  }
  if (data_ptr == nullptr) fail(sample.back().number, "no two data rows alike: not a log?");
  const Shape data_shape = *data_ptr;
  std::size_t d = 0;
  while (d < shapes.size() && !(shapes[d] == data_shape)) ++d;
  PLUMB_ENSURE(d < shapes.size(), "data shape must occur");
  const std::size_t ncol = data_shape.fields;
  layout_.has_header = d > 0 && shapes[d - 1].fields == ncol &&
                       shapes[d - 1].numeric_count() < data_shape.numeric_count();
  const std::size_t preamble_end = layout_.has_header ? d - 1 : d;
  for (std::size_t i = 0; i < preamble_end; ++i) {
    layout_.preamble.push_back(sample[i].text);
    if (!layout_.preamble_rate_hz) layout_.preamble_rate_hz = preamble_rate(sample[i].text);
  }
  if (layout_.preamble_rate_hz)
    layout_.decisions.push_back(
        fmt::format("rate {} Hz from the preamble", *layout_.preamble_rate_hz));
  layout_.first_data_line = sample[d].number;
  layout_.text_columns.resize(ncol);
  for (std::size_t i = 0; i < ncol; ++i) layout_.text_columns[i] = !data_shape.numeric[i];
  // A locale's decimal comma makes numbers text: say so rather than "cannot tell the columns".
  split_fields(sample[d].text, layout_.delimiter, scratch);
  for (std::size_t i = 0; i < ncol && i < scratch.size(); ++i)
    if (layout_.text_columns[i] && looks_like_decimal_comma(scratch[i]))
      fail(sample[d].number,
           fmt::format("field {} \"{}\": a decimal comma (plumb reads 1.5, not 1,5: convert the "
                       "file's commas to points)",
                       i + 1, scratch[i].substr(0, 40)));

  if (layout_.has_header) {
    split_fields(sample[d - 1].text, layout_.delimiter, scratch);
    for (auto f : scratch) layout_.names.emplace_back(f);
  } else {
    for (std::size_t i = 0; i < ncol; ++i) layout_.names.push_back(fmt::format("col{}", i + 1));
  }
  return d;
}

// Roles: as given, from the header, or from the count of numeric columns.
void LogReader::assign_roles() {
  const std::size_t ncol = layout_.text_columns.size();
  layout_.roles.assign(ncol, Role::kNone);
  if (!options_.columns.empty()) {
    if (options_.columns.size() != ncol)
      fail(layout_.first_data_line,
           fmt::format("the column roles given name {} columns but the data rows have {}",
                       options_.columns.size(), ncol),
           Remedy::kNameColumns);
    layout_.roles = options_.columns;
    layout_.columns_given = true;
    layout_.decisions.push_back(options_.columns_decision);
  } else if (layout_.has_header) {
    roles_from_header(layout_);
  } else {
    std::vector<std::size_t> numeric;
    for (std::size_t i = 0; i < ncol; ++i)
      if (!layout_.text_columns[i]) numeric.push_back(i);
    const std::optional<std::vector<Role>> order = roles_for_count(numeric.size());
    if (!order)
      fail(layout_.first_data_line,
           fmt::format("no header and {} numeric columns: cannot tell which is which",
                       numeric.size()),
           Remedy::kNameColumns);
    for (std::size_t k = 0; k < numeric.size(); ++k) layout_.roles[numeric[k]] = (*order)[k];
    std::string names;
    for (Role r : *order) names += fmt::format("{}{}", names.empty() ? "" : ",", role_name(r));
    layout_.decisions.push_back(
        fmt::format("no header; {} numeric columns read as {}", numeric.size(), names));
  }
}

// Time units: as given, from the time column's name, or from the median step of the sampled
// data lines (from `first_data` on).
void LogReader::decide_time_units(const std::vector<Line>& sample, std::size_t first_data) {
  const int tcol = layout_.column_of(Role::kTime);
  if (tcol < 0) return;
  const std::size_t ncol = layout_.text_columns.size();
  const std::string& hint = layout_.unit_hints[static_cast<int>(Role::kTime)];
  if (options_.time_units) {
    layout_.time_units = options_.time_units;
  } else if (auto u = parse_time_units(hint); u && !hint.empty()) {
    layout_.time_units = u;
    layout_.decisions.push_back(
        fmt::format("time units {} from the column name '{}'", to_string(*u), layout_.names[tcol]));
  } else {
    std::vector<std::string_view> scratch;
    std::vector<double> steps;
    double prev = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = first_data; i < sample.size(); ++i) {
      split_fields(sample[i].text, layout_.delimiter, scratch);
      double v;
      if (scratch.size() != ncol || !parse_double(scratch[tcol], v)) continue;
      if (v > prev) steps.push_back(v - prev);
      prev = v;
    }
    if (steps.empty()) {
      layout_.time_units = TimeUnits::kSeconds;
    } else {
      const double median_step = median(steps);
      const auto u = units_from_step(median_step);
      if (!u)
        fail(layout_.first_data_line,
             fmt::format("column '{}': cannot tell the time units from a median step of {:g}",
                         layout_.names[tcol], median_step),
             Remedy::kGiveTimeUnits);
      layout_.time_units = u;
      layout_.decisions.push_back(
          fmt::format("time units {} from the median step {:g}", to_string(*u), median_step));
    }
  }
}

namespace {

// A role's number at [p, end) (a leading '+' allowed), finite and, but for time, in range:
// its end, or nullptr for anything else.
[[gnu::always_inline]] inline const char* read_number(const char* p, const char* end, Role r,
                                                      double& v) {
  const char* const first = p < end && *p == '+' ? p + 1 : p;
  const char* stop = read_plain_decimal(first, end, v);
  if (stop == nullptr) {  // an exponent, 17 digits, inf, junk: the general parser
    const auto res = fast_float::from_chars(first, end, v);
    if (res.ec != std::errc()) return nullptr;
    stop = res.ptr;
  }
  if (!std::isfinite(v) || (r != Role::kTime && std::abs(v) > kMaxReading)) return nullptr;
  return stop;
}

// The usual row in one pass: every role's field a finite number in range that ends exactly at
// the delimiter (the number's own end finds the field's). Anything else (blanks around a
// field, text, a missing or extra field, a bad number) returns false, and the general path
// reads the row again to tell what is wrong; what this accepts, it reads as that path does.
bool parse_plain_row(std::string_view text, const Layout& l, Row& row) {
  const char delim = l.delimiter;
  const char* p = text.data();
  const char* const end = p + text.size();
  const std::size_t n = l.roles.size();
  row.fields.clear();
  row.value.fill(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    const Role r = l.roles[i];
    const char* stop;
    if (r == Role::kNone) {
      const void* d = std::memchr(p, delim, static_cast<std::size_t>(end - p));
      stop = d != nullptr ? static_cast<const char*>(d) : end;
      row.fields.push_back(trim(std::string_view(p, static_cast<std::size_t>(stop - p))));
    } else {
      double v;
      stop = read_number(p, end, r, v);
      if (stop == nullptr || (stop != end && *stop != delim)) return false;
      row.fields.emplace_back(p, static_cast<std::size_t>(stop - p));
      row.value[static_cast<int>(r)] = v;
    }
    if (i + 1 == n) return stop == end;
    if (stop == end) return false;
    p = stop + 1;
  }
  return false;
}

// The same for a log whose fields are separated by runs of blanks (spaces, tabs, and a '\r'
// as split_fields takes it): blanks before the first field and after the last are allowed, as
// there. A text column goes to the general path.
bool parse_plain_blank_row(std::string_view text, const Layout& l, Row& row) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  const char* p = text.data();
  const char* const end = p + text.size();
  const std::size_t n = l.roles.size();
  row.fields.clear();
  row.value.fill(std::numeric_limits<double>::quiet_NaN());
  while (p < end && blank(*p)) ++p;
  for (std::size_t i = 0; i < n; ++i) {
    const Role r = l.roles[i];
    if (r == Role::kNone || p == end) return false;
    double v;
    const char* const stop = read_number(p, end, r, v);
    if (stop == nullptr || (stop != end && !blank(*stop))) return false;
    row.fields.emplace_back(p, static_cast<std::size_t>(stop - p));
    row.value[static_cast<int>(r)] = v;
    p = stop;
    while (p < end && blank(*p)) ++p;
  }
  return p == end;
}

// The one-pass row for the log's delimiter.
bool parse_plain(std::string_view text, const Layout& l, Row& row) {
  return l.delimiter == ' ' ? parse_plain_blank_row(text, l, row) : parse_plain_row(text, l, row);
}

}  // namespace

bool LogReader::parse_row(std::string_view text, std::uint64_t number, Row& row,
                          std::string& error) const {
  row.line = number;
  if (parse_plain(text, layout_, row)) return true;
  split_fields(text, layout_.delimiter, row.fields);
  if (row.fields.size() != layout_.roles.size()) {
    error = fmt::format("expected {} fields, found {}", layout_.roles.size(), row.fields.size());
    // A row cut by another delimiter than the log's: say so, it is the usual cause.
    for (const char d : {',', ';', '\t'}) {
      if (d == layout_.delimiter || (d == '\t' && layout_.delimiter == ' ') ||
          text.find(d) == std::string_view::npos)
        continue;
      error += fmt::format(" (this row is separated by '{}', the log by {})",
                           d == '\t' ? "\\t" : std::string(1, d),
                           layout_.delimiter == ' ' ? std::string("blanks")
                                                    : fmt::format("'{}'", layout_.delimiter));
      break;
    }
    return false;
  }
  row.value.fill(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < layout_.roles.size(); ++i) {
    const Role r = layout_.roles[i];
    if (r == Role::kNone) continue;
    double v;
    if (!parse_double(row.fields[i], v)) {
      const std::string_view f = row.fields[i];
      const std::string q = squash(f);
      std::string_view why = f.empty()                              ? "empty field"
                             : (q == "nan" || q.starts_with("inf")) ? "not a finite number"
                             : looks_like_decimal_comma(f)
                                 ? "a decimal comma (plumb reads 1.5, not 1,5: convert the "
                                   "file's commas to points)"
                                 : "not a number";
      double big;
      const auto res = fast_float::from_chars(f.data(), f.data() + f.size(), big);
      if (res.ec == std::errc() && res.ptr == f.data() + f.size() && !std::isfinite(big))
        why = q.starts_with("inf") || q == "nan" ? "not a finite number" : "beyond double range";
      error = f.empty()
                  ? fmt::format("column '{}': {}", layout_.names[i], why)
                  : fmt::format("column '{}': {}: \"{}\"", layout_.names[i], why, f.substr(0, 40));
      return false;
    }
    if (r != Role::kTime && std::abs(v) > kMaxReading) {
      error = fmt::format("column '{}': beyond float range: \"{}\"", layout_.names[i],
                          row.fields[i].substr(0, 40));
      return false;
    }
    row.value[static_cast<int>(r)] = v;
  }
  return true;
}

bool LogReader::next(Row& row) {
  while (true) {
    std::string_view text;
    std::uint64_t number = 0;
    if (pending_pos_ < pending_.size()) {
      line_storage_ = std::move(pending_[pending_pos_].text);
      number = pending_[pending_pos_].number;
      ++pending_pos_;
      text = line_storage_;
    } else {
      if (!pending_.empty()) {
        pending_.clear();
        pending_.shrink_to_fit();
      }
      if (!read_line(text, number)) return false;
      // A row of numbers and delimiters only is neither blank, a comment nor binary (no
      // control byte gets through that parse, and no text column is there to hold one): it
      // skips those checks. Anything else takes them, then the general path.
      if (plain_rows_ && parse_plain(text, layout_, row)) {
        row.line = number;
        return true;
      }
      text = trim(text);
      if (text.empty() || is_comment_line(text)) continue;
      if (looks_binary(text)) {
        if (!options_.skip_bad_rows) fail(number, "binary data where a text line was expected");
        if (skipped_++ == 0)
          first_skip_ =
              fmt::format("{}:{}: binary data where a text line was expected", path_, number);
        continue;
      }
    }
    std::string error;
    if (parse_row(text, number, row, error)) return true;
    if (!options_.skip_bad_rows) fail(number, error);
    if (skipped_++ == 0) first_skip_ = fmt::format("{}:{}: {}", path_, number, error);
  }
}

}  // namespace plumb::io
