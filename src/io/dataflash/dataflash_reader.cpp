// The DataFlash container: messages framed by 0xA3 0x95 and a type byte, laid out by the FMT
// messages before them, read through a fixed buffer (see docs/drone_logs.md).

#include "plumb/io/dataflash_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "plumb/core/error.hpp"

namespace plumb::io {
namespace {

constexpr unsigned char kHead1 = 0xA3, kHead2 = 0x95;
constexpr std::uint8_t kFmtType = 128;
// FMT's payload: type u8, length u8, name char[4], format char[16], labels char[64].
constexpr std::size_t kFmtLength = 3 + 1 + 1 + 4 + 16 + 64;
constexpr std::size_t kBufferBytes = 1 << 20;

template <typename T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof v);
  }
  return v;
}

// The size of a format character's field and the scale of its stored value; false for a
// character DataFlash does not define (AP_Logger's LogStructure.h lists them).
bool code_layout(char c, std::size_t& bytes, double& scale, bool& numeric) {
  scale = 1.0;
  numeric = true;
  switch (c) {
    case 'b':
    case 'B':
    case 'M':
      bytes = 1;
      return true;
    case 'h':
    case 'H':
      bytes = 2;
      return true;
    case 'c':
    case 'C':
      bytes = 2;
      scale = 0.01;
      return true;
    case 'i':
    case 'I':
    case 'f':
      bytes = 4;
      return true;
    case 'e':
    case 'E':
      bytes = 4;
      scale = 0.01;
      return true;
    case 'L':
      bytes = 4;
      scale = 1e-7;
      return true;
    case 'd':
    case 'q':
    case 'Q':
      bytes = 8;
      return true;
    case 'n':
      bytes = 4;
      numeric = false;
      return true;
    case 'N':
      bytes = 16;
      numeric = false;
      return true;
    case 'Z':
      bytes = 64;
      numeric = false;
      return true;
    case 'a':
      bytes = 64;
      numeric = false;
      return true;
    default:
      return false;
  }
}

std::string_view until_nul(std::string_view s) {
  const auto end = s.find('\0');
  return end == std::string_view::npos ? s : s.substr(0, end);
}

std::vector<std::string> split_labels(std::string_view labels) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= labels.size()) {
    const auto comma = labels.find(',', start);
    const auto end = comma == std::string_view::npos ? labels.size() : comma;
    out.emplace_back(labels.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (out.size() == 1 && out.front().empty()) out.clear();
  return out;
}

}  // namespace

const DataflashField* DataflashFormat::find(std::string_view n) const {
  for (const auto& f : fields)
    if (f.name == n) return &f;
  return nullptr;
}

double DataflashMessage::number(const DataflashField& f) const {
  if (!f.numeric || f.offset + f.bytes > payload.size())
    return std::numeric_limits<double>::quiet_NaN();
  const char* p = payload.data() + f.offset;
  double v = 0.0;
  switch (f.code) {
    case 'b':
      v = static_cast<std::int8_t>(*p);
      break;
    case 'B':
    case 'M':
      v = static_cast<unsigned char>(*p);
      break;
    case 'h':
    case 'c':
      v = load<std::int16_t>(p);
      break;
    case 'H':
    case 'C':
      v = load<std::uint16_t>(p);
      break;
    case 'i':
    case 'e':
    case 'L':
      v = load<std::int32_t>(p);
      break;
    case 'I':
    case 'E':
      v = load<std::uint32_t>(p);
      break;
    case 'f':
      v = std::bit_cast<float>(load<std::uint32_t>(p));
      break;
    case 'd':
      v = std::bit_cast<double>(load<std::uint64_t>(p));
      break;
    case 'q':
      v = static_cast<double>(load<std::int64_t>(p));
      break;
    case 'Q':
      v = static_cast<double>(load<std::uint64_t>(p));
      break;
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
  return f.scale == 1.0 ? v : v * f.scale;
}

std::uint64_t DataflashMessage::integer(const DataflashField& f) const {
  if (f.offset + f.bytes > payload.size()) return 0;
  const char* p = payload.data() + f.offset;
  switch (f.code) {
    case 'B':
    case 'M':
      return static_cast<unsigned char>(*p);
    case 'H':
      return load<std::uint16_t>(p);
    case 'I':
      return load<std::uint32_t>(p);
    case 'Q':
      return load<std::uint64_t>(p);
    case 'q':
      return static_cast<std::uint64_t>(std::max<std::int64_t>(0, load<std::int64_t>(p)));
    case 'i':
      return static_cast<std::uint64_t>(std::max<std::int32_t>(0, load<std::int32_t>(p)));
    default:
      return 0;
  }
}

std::string_view DataflashMessage::text(const DataflashField& f) const {
  if (f.offset + f.bytes > payload.size()) return {};
  return until_nul(payload.substr(f.offset, f.bytes));
}

DataflashReader::DataflashReader(const std::string& path) : path_(path), buf_(kBufferBytes) {
  mult_values_.fill(std::numeric_limits<double>::quiet_NaN());
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{}: is a directory, not a DataFlash log", path));
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  const auto size = std::filesystem::file_size(path, ec);
  size_ = ec ? 0 : size;
  if (!fill(3) || static_cast<unsigned char>(buf_[0]) != kHead1 ||
      static_cast<unsigned char>(buf_[1]) != kHead2) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(fmt::format(
        "{}: not an ArduPilot DataFlash log (expected its first bytes to be a message header, "
        "0xA3 0x95)",
        path));
  }
}

DataflashReader::~DataflashReader() {
  if (file_) std::fclose(file_);
}

bool DataflashReader::fill(std::size_t n) {
  if (available() >= n) return true;
  if (buf_begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + buf_begin_, available());
    buf_end_ -= buf_begin_;
    buf_begin_ = 0;
  }
  if (buf_.size() < n) buf_.resize(n);
  while (available() < n && file_) {
    const std::size_t got = std::fread(buf_.data() + buf_end_, 1, buf_.size() - buf_end_, file_);
    if (got == 0) break;
    buf_end_ += got;
  }
  return available() >= n;
}

void DataflashReader::consume(std::size_t n) {
  buf_begin_ += n;
  pos_ += n;
}

// Past the current byte to the next 0xA3 0x95; false when the file ends first.
bool DataflashReader::skip_to_header(bool counted_as_garbage) {
  const std::uint64_t from = pos_;
  consume(1);
  for (;;) {
    if (!fill(2)) {
      consume(available());
      break;
    }
    const char* b = buf_.data() + buf_begin_;
    const char* e = buf_.data() + buf_end_;
    const char* p =
        static_cast<const char*>(std::memchr(b, kHead1, static_cast<std::size_t>(e - b)));
    if (!p) {
      consume(static_cast<std::size_t>(e - b));
      continue;
    }
    consume(static_cast<std::size_t>(p - b));
    if (!fill(2)) continue;
    if (static_cast<unsigned char>(buf_[buf_begin_ + 1]) == kHead2) break;
    consume(1);
  }
  if (counted_as_garbage) {
    if (garbage_places_++ == 0) first_garbage_at_ = from;
    garbage_bytes_ += pos_ - from;
  }
  return available() >= 2;
}

bool DataflashReader::next(DataflashMessage& m) {
  if (!damage_.empty()) return false;
  for (;;) {
    if (!fill(3)) {
      if (available() > 0 && available() < 3 &&
          static_cast<unsigned char>(buf_[buf_begin_]) == kHead1)
        damage_ = fmt::format(
            "{}: cut short at byte {}: a message header without its type; read "
            "up to there",
            path_, pos_);
      else if (available() > 0)
        skip_to_header(true);
      return false;
    }
    const auto* h = reinterpret_cast<const unsigned char*>(buf_.data() + buf_begin_);
    if (h[0] != kHead1 || h[1] != kHead2) {
      skip_to_header(true);
      continue;
    }
    const std::uint8_t type = h[2];
    const DataflashFormat* f = formats_[type].get();
    if (type != kFmtType && !f) {
      if (unknown_++ == 0) {
        first_unknown_at_ = pos_;
        first_unknown_type_ = type;
      }
      skip_to_header(false);
      continue;
    }
    const std::size_t length = type == kFmtType ? kFmtLength : f->length;
    if (!fill(length)) {
      damage_ = fmt::format(
          "{}: cut short at byte {}: its {} message needs {} bytes, {} remain; read up to there",
          path_, pos_, type == kFmtType ? "FMT" : f->name, length, available());
      return false;
    }
    const std::uint64_t offset = pos_;
    const std::string_view payload(buf_.data() + buf_begin_ + 3, length - 3);
    consume(length);
    if (type == kFmtType) {
      take_fmt(payload, offset);
      continue;
    }
    m.format = f;
    m.payload = payload;
    m.file_offset = offset;
    if (f->name == "FMTU") {
      take_fmtu(m);
      continue;
    }
    if (f->name == "UNIT") {
      take_unit(m);
      continue;
    }
    if (f->name == "MULT") {
      take_mult(m);
      continue;
    }
    m.index = count_++;
    return true;
  }
}

void DataflashReader::take_fmt(std::string_view p, std::uint64_t offset) {
  auto f = std::make_unique<DataflashFormat>();
  f->type = static_cast<std::uint8_t>(p[0]);
  f->length = static_cast<unsigned char>(p[1]);
  f->name = std::string(until_nul(p.substr(2, 4)));
  f->format = std::string(until_nul(p.substr(6, 16)));
  const std::vector<std::string> labels = split_labels(until_nul(p.substr(22, 64)));
  const std::string what = fmt::format("{}: byte {}: FMT of type {} ('{}')", path_, offset,
                                       static_cast<int>(f->type), f->name);
  if (f->type == kFmtType) return;  // FMT describing itself: its layout is fixed
  if (f->length < 3)
    throw InputError(
        fmt::format("{}: field length: {} is less than the 3 header bytes", what, f->length));
  std::size_t at = 0;
  for (std::size_t i = 0; i < f->format.size(); ++i) {
    DataflashField field;
    field.code = f->format[i];
    if (!code_layout(field.code, field.bytes, field.scale, field.numeric))
      throw InputError(fmt::format("{}: field format: '{}' is not a DataFlash format character",
                                   what, field.code));
    field.offset = at;
    // A field without a label (the labels are cut at 64 characters) is named by its place.
    field.name = i < labels.size() ? labels[i] : fmt::format("field{}", i + 1);
    at += field.bytes;
    f->fields.push_back(std::move(field));
  }
  if (f->length != 3 + at)
    throw InputError(fmt::format("{}: field length: {} bytes, but the format '{}' implies {}", what,
                                 f->length, f->format, 3 + at));
  apply_units(*f);
  auto& slot = formats_[f->type];
  if (slot && slot->format == f->format && slot->name == f->name) return;
  if (slot) retired_.push_back(std::move(slot));
  slot = std::move(f);
}

void DataflashReader::take_fmtu(const DataflashMessage& m) {
  const DataflashField* type = m.format->find("FmtType");
  const DataflashField* units = m.format->find("UnitIds");
  const DataflashField* mults = m.format->find("MultIds");
  if (!type || !units || !mults) return;
  const auto t = static_cast<std::uint8_t>(m.integer(*type));
  units_by_type_[t] = {std::string(m.text(*units)), std::string(m.text(*mults)), true};
  ++fmtu_;
  if (formats_[t]) apply_units(*formats_[t]);
}

namespace {
// A UNIT or MULT id: the field's first byte, a character.
int id_of(const DataflashMessage& m, const DataflashField* id) {
  if (!id || id->bytes < 1 || id->offset >= m.payload.size()) return -1;
  return static_cast<unsigned char>(m.payload[id->offset]);
}
}  // namespace

// ArduPilot writes the FMTU messages before the UNIT and MULT tables they refer to, so every
// format's units are resolved again as each table entry arrives.
void DataflashReader::take_unit(const DataflashMessage& m) {
  const int id = id_of(m, m.format->find("Id"));
  const DataflashField* label = m.format->find("Label");
  if (id < 0 || !label) return;
  unit_names_[static_cast<std::size_t>(id)] = std::string(m.text(*label));
  reapply_units();
}

void DataflashReader::take_mult(const DataflashMessage& m) {
  const int id = id_of(m, m.format->find("Id"));
  const DataflashField* mult = m.format->find("Mult");
  if (id < 0 || !mult) return;
  mult_values_[static_cast<std::size_t>(id)] = m.number(*mult);
  reapply_units();
}

void DataflashReader::reapply_units() {
  for (auto& f : formats_)
    if (f) apply_units(*f);
}

void DataflashReader::apply_units(DataflashFormat& f) {
  const Units& u = units_by_type_[f.type];
  if (!u.given) return;
  for (std::size_t i = 0; i < f.fields.size(); ++i) {
    if (i < u.units.size()) f.fields[i].unit = unit_names_[static_cast<unsigned char>(u.units[i])];
    if (i < u.mults.size())
      f.fields[i].multiplier = mult_values_[static_cast<unsigned char>(u.mults[i])];
  }
}

std::string DataflashReader::skipped_summary() const {
  std::vector<std::string> parts;
  if (garbage_places_ > 0)
    parts.push_back(
        fmt::format("{} bytes that were not a message at {} places (the first at byte "
                    "{}) were skipped to the next message header",
                    garbage_bytes_, garbage_places_, first_garbage_at_));
  if (unknown_ > 0)
    parts.push_back(
        fmt::format("{} messages of types no FMT had described (the first of type {} "
                    "at byte {}) were skipped",
                    unknown_, first_unknown_type_, first_unknown_at_));
  if (parts.empty()) return {};
  return fmt::format("{}: {}", path_, fmt::join(parts, "; "));
}

}  // namespace plumb::io
