// The ULog container: header, definitions, then data-section messages read one at a time
// through a fixed buffer (see docs/drone_logs.md).

#include "plumb/io/ulog_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "plumb/core/error.hpp"

namespace plumb::io {
namespace {

constexpr unsigned char kMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
constexpr std::size_t kBufferBytes = 1 << 20;
// Nested formats deeper than this are taken for a cycle.
constexpr int kMaxNesting = 16;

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

struct BaseType {
  std::string_view name;
  UlogType type;
  std::size_t bytes;
};
constexpr BaseType kBaseTypes[] = {
    {"int8_t", UlogType::kInt8, 1},   {"uint8_t", UlogType::kUInt8, 1},
    {"int16_t", UlogType::kInt16, 2}, {"uint16_t", UlogType::kUInt16, 2},
    {"int32_t", UlogType::kInt32, 4}, {"uint32_t", UlogType::kUInt32, 4},
    {"int64_t", UlogType::kInt64, 8}, {"uint64_t", UlogType::kUInt64, 8},
    {"float", UlogType::kFloat, 4},   {"double", UlogType::kDouble, 8},
    {"bool", UlogType::kBool, 1},     {"char", UlogType::kChar, 1},
};

const BaseType* base_type(std::string_view name) {
  for (const auto& b : kBaseTypes)
    if (b.name == name) return &b;
  return nullptr;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\0')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.remove_suffix(1);
  return s;
}

// "float[3] gyro_rad" -> type "float", array 3, name "gyro_rad"; false when malformed.
bool split_field(std::string_view text, std::string& type, int& array, std::string& name) {
  text = trim(text);
  const auto space = text.find(' ');
  if (space == std::string_view::npos) return false;
  std::string_view t = text.substr(0, space);
  name = std::string(trim(text.substr(space + 1)));
  array = 0;
  if (const auto open = t.find('['); open != std::string_view::npos) {
    if (t.back() != ']') return false;
    const std::string_view n = t.substr(open + 1, t.size() - open - 2);
    if (n.empty() || n.size() > 6) return false;
    for (char c : n)
      if (c < '0' || c > '9') return false;
    array = std::stoi(std::string(n));
    if (array <= 0) return false;
    t = t.substr(0, open);
  }
  type = std::string(t);
  return !type.empty() && !name.empty();
}

double scalar(const char* p, UlogType t) {
  switch (t) {
    case UlogType::kInt8:
      return static_cast<std::int8_t>(*p);
    case UlogType::kUInt8:
    case UlogType::kBool:
    case UlogType::kChar:
      return static_cast<unsigned char>(*p);
    case UlogType::kInt16:
      return load<std::int16_t>(p);
    case UlogType::kUInt16:
      return load<std::uint16_t>(p);
    case UlogType::kInt32:
      return load<std::int32_t>(p);
    case UlogType::kUInt32:
      return load<std::uint32_t>(p);
    case UlogType::kInt64:
      return static_cast<double>(load<std::int64_t>(p));
    case UlogType::kUInt64:
      return static_cast<double>(load<std::uint64_t>(p));
    case UlogType::kFloat:
      return std::bit_cast<float>(load<std::uint32_t>(p));
    case UlogType::kDouble:
      return std::bit_cast<double>(load<std::uint64_t>(p));
    case UlogType::kNested:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// An information value as text: strings as they are, numbers printed.
std::string value_text(const std::string& type, int array, std::string_view v) {
  if (type == "char") {
    const auto end = v.find('\0');
    return std::string(end == std::string_view::npos ? v : v.substr(0, end));
  }
  const BaseType* b = base_type(type);
  if (!b || v.size() < b->bytes * (array ? array : 1)) return fmt::format("({} bytes)", v.size());
  std::string out;
  for (int i = 0; i < (array ? array : 1); ++i) {
    if (i) out += ' ';
    if (b->type == UlogType::kUInt64)
      out += fmt::format("{}", load<std::uint64_t>(v.data() + i * b->bytes));
    else if (b->type == UlogType::kInt64)
      out += fmt::format("{}", load<std::int64_t>(v.data() + i * b->bytes));
    else
      out += fmt::format("{:.9g}", scalar(v.data() + i * b->bytes, b->type));
  }
  return out;
}

}  // namespace

const UlogField* UlogFormat::find(std::string_view name) const {
  const auto dot = name.find('.');
  const std::string_view head = name.substr(0, dot);
  for (const auto& f : fields) {
    if (f.name != head) continue;
    if (dot == std::string_view::npos) return &f;
    return f.nested ? f.nested->find(name.substr(dot + 1)) : nullptr;
  }
  return nullptr;
}

double UlogData::number(const UlogField& field, int i) const {
  const std::size_t at = field.offset + static_cast<std::size_t>(i) * field.element_bytes;
  if (field.type == UlogType::kNested || at + field.element_bytes > bytes.size())
    return std::numeric_limits<double>::quiet_NaN();
  return scalar(bytes.data() + at, field.type);
}

std::uint64_t UlogData::integer(const UlogField& field, int i) const {
  const std::size_t at = field.offset + static_cast<std::size_t>(i) * field.element_bytes;
  if (at + field.element_bytes > bytes.size()) return 0;
  const char* p = bytes.data() + at;
  switch (field.type) {
    case UlogType::kUInt64:
      return load<std::uint64_t>(p);
    case UlogType::kInt64:
      return static_cast<std::uint64_t>(load<std::int64_t>(p));
    case UlogType::kUInt32:
      return load<std::uint32_t>(p);
    case UlogType::kUInt16:
      return load<std::uint16_t>(p);
    case UlogType::kUInt8:
      return static_cast<unsigned char>(*p);
    default:
      break;
  }
  const double v = number(field, i);
  return v >= 0 && v < 1.8e19 ? static_cast<std::uint64_t>(v) : 0;
}

std::uint64_t UlogData::timestamp_us() const {
  const UlogField* t = subscription->format->find("timestamp");
  return t ? integer(*t) : 0;
}

UlogReader::UlogReader(const std::string& path) : path_(path), buf_(kBufferBytes) {
  std::error_code ec;
  size_ = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(fmt::format("{}: cannot read: {}", path, ec.message()));
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw InputError(fmt::format("{}: cannot open", path));
  if (!fill(16) || std::memcmp(buf_.data(), kMagic, 7) != 0) {
    std::fclose(file_);
    throw InputError(
        fmt::format("{}: not a ULog file (it does not start with ULog's magic bytes)", path));
  }
  version_ = static_cast<unsigned char>(buf_[7]);
  start_us_ = load<std::uint64_t>(buf_.data() + 8);
  buf_begin_ += 16;
  pos_ = 16;
  try {
    Header h;
    bool first = true;
    while (read_message(h)) {
      if (h.type == 'B' && first) {
        take_flag_bits();
      } else if (h.type == 'F' || h.type == 'I' || h.type == 'M' || h.type == 'P' ||
                 h.type == 'Q') {
        take_definition(h);
      } else {
        pending_ = h;  // the data section starts here
        break;
      }
      first = false;
    }
    for (auto& [name, f] : formats_) resolve(*f, 0);
  } catch (...) {
    std::fclose(file_);
    throw;
  }
}

UlogReader::~UlogReader() {
  if (file_) std::fclose(file_);
}

std::string UlogReader::where() const {
  return fmt::format("{}: at byte {} of {}", path_, msg_offset_, size_);
}

void UlogReader::stop(std::string why) {
  if (damage_.empty())
    damage_ = fmt::format("{}: {} at byte {} of {}; read the {} data messages before it", path_,
                          why, msg_offset_, size_, data_count_);
  ended_ = true;
}

bool UlogReader::fill(std::size_t n) {
  if (buf_end_ - buf_begin_ >= n) return true;
  if (buf_begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + buf_begin_, buf_end_ - buf_begin_);
    buf_end_ -= buf_begin_;
    buf_begin_ = 0;
  }
  while (buf_end_ < n) {
    const std::size_t got = std::fread(buf_.data() + buf_end_, 1, buf_.size() - buf_end_, file_);
    if (got == 0) return false;
    buf_end_ += got;
  }
  return true;
}

// Reads the next message into body_; false at the end (or damage, then stop() was called).
// Append points are honoured here: a message that would run across one is dropped and
// reading goes on at the append point.
bool UlogReader::read_message(Header& h) {
  for (;;) {
    if (ended_) return false;
    msg_offset_ = pos_;
    while (next_append_ < appended_.size() && appended_[next_append_] < pos_) ++next_append_;
    if (!fill(3)) {
      if (buf_end_ - buf_begin_ > 0) stop("cut short in a message header");
      ended_ = true;
      return false;
    }
    h.size = load<std::uint16_t>(buf_.data() + buf_begin_);
    h.type = buf_[buf_begin_ + 2];
    const std::uint64_t end = pos_ + 3 + h.size;
    if (next_append_ < appended_.size() && end > appended_[next_append_] &&
        appended_[next_append_] < size_) {
      const std::uint64_t to = appended_[next_append_++];
      if (std::fseek(file_, static_cast<long>(to), SEEK_SET) != 0) {
        stop("cannot seek to the appended data");
        return false;
      }
      buf_begin_ = buf_end_ = 0;
      pos_ = to;
      ++cut_at_append_;
      continue;
    }
    if (!fill(3 + static_cast<std::size_t>(h.size))) {
      stop(fmt::format("cut short: a '{}' message of {} bytes runs past the end",
                       std::isprint(static_cast<unsigned char>(h.type)) ? h.type : '?', h.size));
      return false;
    }
    body_ = std::string_view(buf_.data() + buf_begin_ + 3, h.size);
    buf_begin_ += 3 + h.size;
    pos_ = end;
    return true;
  }
}

void UlogReader::take_flag_bits() {
  if (body_.size() < 40)
    throw InputError(
        fmt::format("{}: its flag bits message holds {} bytes, not 40", where(), body_.size()));
  const auto* incompat = reinterpret_cast<const unsigned char*>(body_.data() + 8);
  // Bit 0 of the first byte says data is appended; any other bit is a change of the format
  // that a reader must not guess at.
  if ((incompat[0] & ~1u) != 0 ||
      std::any_of(incompat + 1, incompat + 8, [](unsigned char c) { return c != 0; }))
    throw InputError(fmt::format(
        "{}: sets incompatible flag bits ({:02x} {:02x} {:02x} {:02x} {:02x} {:02x} {:02x} "
        "{:02x}) beyond 'data appended'; this ULog is of a newer format than plumb reads",
        path_, incompat[0], incompat[1], incompat[2], incompat[3], incompat[4], incompat[5],
        incompat[6], incompat[7]));
  if (incompat[0] & 1u)
    for (int i = 0; i < 3; ++i)
      if (const auto off = load<std::uint64_t>(body_.data() + 16 + 8 * i); off != 0)
        appended_.push_back(off);
  std::sort(appended_.begin(), appended_.end());
}

void UlogReader::take_definition(const Header& h) {
  switch (h.type) {
    case 'F':
      take_format(body_);
      break;
    case 'I':
      take_info(body_, false);
      break;
    case 'M':
      take_info(body_, true);
      break;
    case 'P':
      take_parameter(body_, false);
      break;
    case 'Q':
      take_parameter(body_, true);
      break;
    default:
      break;
  }
}

void UlogReader::take_format(std::string_view text) {
  text = trim(text);
  const auto colon = text.find(':');
  if (colon == std::string_view::npos || colon == 0)
    throw InputError(fmt::format("{}: a format definition without 'name:' ({:.60})", where(),
                                 std::string(text)));
  auto f = std::make_unique<UlogFormat>();
  f->name = std::string(text.substr(0, colon));
  std::string_view rest = text.substr(colon + 1);
  while (!rest.empty()) {
    const auto semi = rest.find(';');
    const std::string_view item = trim(rest.substr(0, semi));
    rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
    if (item.empty()) continue;
    UlogField field;
    if (!split_field(item, field.type_name, field.array, field.name))
      throw InputError(fmt::format("{}: format '{}': field '{}' is not 'type name'", where(),
                                   f->name, std::string(item)));
    const BaseType* b = base_type(field.type_name);
    field.type = b ? b->type : UlogType::kNested;
    field.element_bytes = b ? b->bytes : 0;
    f->fields.push_back(std::move(field));
  }
  // A second definition of a name keeps the first: subscriptions point at it.
  const std::string name = f->name;
  formats_.try_emplace(name, std::move(f));
}

// Offsets and sizes of a format, its nested formats resolved first.
void UlogReader::resolve(UlogFormat& f, int depth) {
  if (f.resolved) return;
  if (depth > kMaxNesting)
    throw InputError(fmt::format("{}: format '{}' nests more than {} deep (a cycle?)", path_,
                                 f.name, kMaxNesting));
  std::size_t at = 0;
  for (auto& field : f.fields) {
    if (field.type == UlogType::kNested) {
      auto it = formats_.find(field.type_name);
      if (it == formats_.end())
        throw InputError(
            fmt::format("{}: format '{}': field '{}' has type '{}', which no format "
                        "defines",
                        path_, f.name, field.name, field.type_name));
      resolve(*it->second, depth + 1);
      field.nested = it->second.get();
      field.element_bytes = it->second->bytes;
    }
    field.offset = at;
    at += field.bytes();
  }
  f.bytes = at;
  f.resolved = true;
}

void UlogReader::take_info(std::string_view body, bool multi) {
  std::size_t skip = multi ? 1 : 0;
  if (body.size() < skip + 1) return;
  const bool continued = multi && body[0] != 0;
  const auto key_len = static_cast<unsigned char>(body[skip]);
  if (body.size() < skip + 1 + key_len) return;
  std::string type, name;
  int array = 0;
  if (!split_field(body.substr(skip + 1, key_len), type, array, name)) return;
  const std::string value = value_text(type, array, body.substr(skip + 1 + key_len));
  if (continued)
    info_[name] += value;
  else if (multi && info_.count(name))
    info_[name] += "\n" + value;
  else
    info_[name] = value;
}

void UlogReader::take_parameter(std::string_view body, bool is_default) {
  const std::size_t skip = is_default ? 1 : 0;
  if (body.size() < skip + 1) return;
  const auto key_len = static_cast<unsigned char>(body[skip]);
  if (body.size() < skip + 1 + key_len + 4) return;
  std::string type, name;
  int array = 0;
  if (!split_field(body.substr(skip + 1, key_len), type, array, name)) return;
  const char* v = body.data() + skip + 1 + key_len;
  UlogParameter p;
  p.is_float = type == "float";
  p.value = p.is_float ? static_cast<double>(std::bit_cast<float>(load<std::uint32_t>(v)))
                       : static_cast<double>(load<std::int32_t>(v));
  (is_default ? defaults_ : parameters_)[name] = p;
}

void UlogReader::take_subscription(std::string_view body) {
  if (body.size() < 4) {
    stop("a subscription message shorter than 4 bytes");
    return;
  }
  UlogSubscription s;
  s.multi_id = static_cast<unsigned char>(body[0]);
  s.msg_id = load<std::uint16_t>(body.data() + 1);
  s.name = std::string(trim(body.substr(3)));
  auto it = formats_.find(s.name);
  if (it == formats_.end()) {
    stop(fmt::format("a subscription to '{}', which no format defines", s.name));
    return;
  }
  try {
    resolve(*it->second, 0);  // a format defined in the data section
  } catch (const InputError& e) {
    stop(e.what());
    return;
  }
  s.format = it->second.get();
  subscriptions_[s.msg_id] = std::move(s);
}

bool UlogReader::next(UlogData& d) {
  Header h;
  for (;;) {
    if (pending_) {
      h = *pending_;
      pending_.reset();
    } else if (!read_message(h)) {
      return false;
    }
    switch (h.type) {
      case 'D': {
        if (body_.size() < 2) {
          stop("a data message shorter than its message id");
          return false;
        }
        const auto id = load<std::uint16_t>(body_.data());
        auto it = subscriptions_.find(id);
        if (it == subscriptions_.end()) {
          stop(fmt::format("a data message for msg_id {}, which no subscription names", id));
          return false;
        }
        d.subscription = &it->second;
        d.bytes = body_.substr(2);
        d.file_offset = msg_offset_;
        d.index = data_count_++;
        return true;
      }
      case 'A':
        take_subscription(body_);
        break;
      case 'L':
        ++logged_;
        break;
      case 'C':
        ++tagged_;
        break;
      case 'O':
        ++dropouts_;
        if (body_.size() >= 2) dropout_ms_ += load<std::uint16_t>(body_.data());
        break;
      case 'P':
      case 'Q':
      case 'I':
      case 'M':
      case 'F':
        take_definition(h);
        break;
      case 'R':
      case 'S':
        break;
      default:
        ++unknown_;
        break;
    }
    if (ended_) return false;
  }
}

}  // namespace plumb::io
