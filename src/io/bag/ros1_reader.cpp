// ROS 1 bag format 2.0 (wiki.ros.org/Bags/Format/2.0): records `u32 header_len | header |
// u32 data_len | data`, the header a list of `u32 len | name=value` fields. Messages live in
// chunks (none, bz2 or LZ4 frame). When the bag's index is intact its chunks are read in
// time order (rosbag may write them out of order); otherwise (a crashed or unindexed bag) the
// records are read front to back, up to the first damaged or incomplete one.

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "io/bag/bag_stream.hpp"
#include "plumb/core/error.hpp"

namespace plumb::io::bag {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
enum Op : std::uint8_t {
  kMessageData = 0x02,
  kBagHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07,
};

// A record's header fields by name (values are binary).
using Fields = std::map<std::string_view, std::string_view, std::less<>>;

bool parse_fields(std::string_view header, Fields& out) {
  out.clear();
  Cursor c(header);
  while (c.left() > 0) {
    const std::string_view f = c.str32();
    if (!c.ok()) return false;
    const auto eq = f.find('=');
    if (eq == std::string_view::npos) return false;
    out.emplace(f.substr(0, eq), f.substr(eq + 1));
  }
  return true;
}

template <typename T>
std::optional<T> field(const Fields& f, std::string_view name) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != sizeof(T)) return std::nullopt;
  Cursor c(it->second);
  return c.get<T>();
}

std::string text_field(const Fields& f, std::string_view name) {
  const auto it = f.find(name);
  return it == f.end() ? std::string() : std::string(it->second);
}

// One record split into its parts; false when it runs past the bytes given.
struct Record {
  Fields fields;
  std::uint8_t op = 0;
  std::string_view data;
};
bool parse_record(Cursor& c, Record& r) {
  const std::string_view header = c.str32();
  const std::string_view data = c.str32();
  if (!c.ok() || !parse_fields(header, r.fields)) return false;
  const auto op = field<std::uint8_t>(r.fields, "op");
  if (!op) return false;
  r.op = *op;
  r.data = data;
  return true;
}

class Ros1Stream : public MessageStream {
 public:
  explicit Ros1Stream(const std::string& path);
  bool next(Message& m) override;
  std::vector<Connection> catalog() override;
  [[nodiscard]] std::uint64_t bytes_read() const override { return pos_; }
  [[nodiscard]] std::uint64_t total_bytes() const override { return file_.size(); }
  [[nodiscard]] std::string describe() const override {
    std::string c;
    for (const auto& k : compressions_) c += (c.empty() ? "" : ", ") + k;
    return fmt::format("ROS 1 bag ({} chunks{})", c.empty() ? "no" : c,
                       plan_.empty() ? ", unindexed" : "");
  }

 private:
  // Reads the record at `at` (header and data) into `buf`; false at the end or damage.
  bool read_record(std::uint64_t at, std::string& buf, Record& r, std::uint64_t& next_at);
  bool read_index(std::uint64_t index_pos);
  void add_connection_record(const Record& r);
  bool open_chunk(const Record& r, std::uint64_t at);
  bool message_of(const Record& r, Message& m);
  bool next_linear(Message& m);
  void stop(std::string why) {
    done_ = true;
    if (damage_.empty()) damage_ = std::move(why);
  }

  File file_;
  std::uint64_t pos_ = 0, data_start_ = 0;
  bool done_ = false;
  std::vector<std::uint64_t> plan_;  // chunk offsets in time order (from the index)
  std::size_t plan_pos_ = 0;
  std::string record_, chunk_;
  bool in_chunk_ = false;
  std::size_t chunk_pos_ = 0;
  std::uint64_t chunk_at_ = 0;
  std::unordered_map<std::uint32_t, std::size_t> conns_;
  std::set<std::string> compressions_;
  std::uint64_t messages_ = 0;
};

Ros1Stream::Ros1Stream(const std::string& path) : file_(path) {
  std::string head;
  if (!file_.read(0, kMagic.size(), head) || head != kMagic)
    throw InputError(
        fmt::format("{}: not a ROS 1 bag of format 2.0 (no '#ROSBAG V2.0' line)", path));
  Record r;
  std::uint64_t next_at = 0;
  if (!read_record(kMagic.size(), record_, r, next_at) || r.op != kBagHeader)
    throw InputError(fmt::format("{}: its bag header record is missing or damaged", path));
  data_start_ = pos_ = next_at;
  const auto index_pos = field<std::uint64_t>(r.fields, "index_pos").value_or(0);
  if (index_pos >= data_start_ && index_pos < file_.size() && !read_index(index_pos)) {
    plan_.clear();
    connections_.clear();
    conns_.clear();
  }
}

bool Ros1Stream::read_record(std::uint64_t at, std::string& buf, Record& r,
                             std::uint64_t& next_at) {
  std::string len;
  if (!file_.read(at, 4, len)) return false;
  Cursor lc(len);
  const auto header_len = lc.get<std::uint32_t>();
  std::string data_len_bytes;
  if (!file_.read(at + 4 + header_len, 4, data_len_bytes)) return false;
  Cursor dc(data_len_bytes);
  const auto data_len = dc.get<std::uint32_t>();
  const std::uint64_t total = 8ull + header_len + data_len;
  if (!file_.read(at, total, buf)) return false;
  Cursor c(buf);
  if (!parse_record(c, r)) return false;
  next_at = at + total;
  return true;
}

bool Ros1Stream::read_index(std::uint64_t index_pos) {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunks;  // (start time, offset)
  std::uint64_t at = index_pos, next_at = 0;
  std::string buf;
  Record r;
  while (at < file_.size()) {
    if (!read_record(at, buf, r, next_at)) return false;
    if (r.op == kConnection) add_connection_record(r);
    if (r.op == kChunkInfo) {
      const auto pos = field<std::uint64_t>(r.fields, "chunk_pos");
      const auto start = field<std::uint64_t>(r.fields, "start_time");
      if (!pos || !start) return false;
      // Times are secs then nsecs (u32 each): as a little-endian u64, nsecs would weigh most.
      const std::uint64_t t = (*start & 0xFFFFFFFFu) * 1000000000ull + (*start >> 32);
      chunks.emplace_back(t, *pos);
    }
    at = next_at;
  }
  std::stable_sort(chunks.begin(), chunks.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& c : chunks) plan_.push_back(c.second);
  return !plan_.empty();
}

void Ros1Stream::add_connection_record(const Record& r) {
  const auto id = field<std::uint32_t>(r.fields, "conn");
  if (!id || conns_.count(*id)) return;
  Fields h;
  if (!parse_fields(r.data, h)) return;
  Connection c;
  c.topic = text_field(h, "topic");
  if (c.topic.empty()) c.topic = text_field(r.fields, "topic");
  c.type = text_field(h, "type");
  c.definition = text_field(h, "message_definition");
  c.encoding_name = "ros1";
  c.encoding = Encoding::kRos1;
  conns_[*id] = add_connection(std::move(c));
}

bool Ros1Stream::open_chunk(const Record& r, std::uint64_t at) {
  const std::string compression = text_field(r.fields, "compression");
  const auto size = field<std::uint32_t>(r.fields, "size").value_or(0);
  bool ok = false;
  if (compression == "none") {
    chunk_.assign(r.data);
    ok = chunk_.size() == size;
  } else if (compression == "bz2") {
    ok = bz2_decompress(r.data, size, chunk_);
  } else if (compression == "lz4") {
    ok = lz4f_decompress(r.data, size, chunk_);
  } else {
    stop(
        fmt::format("{}: the chunk at byte {} is compressed with '{}', which plumb does not "
                    "read (none, bz2 or lz4); read the {} messages before it",
                    file_.path(), at, compression, messages_));
    return false;
  }
  if (!ok) {
    stop(
        fmt::format("{}: the chunk at byte {} ({}) is damaged: it does not decompress to its "
                    "{} bytes; read the {} messages before it",
                    file_.path(), at, compression, size, messages_));
    return false;
  }
  compressions_.insert(compression == "none" ? "uncompressed" : compression);
  in_chunk_ = true;
  chunk_pos_ = 0;
  chunk_at_ = at;
  return true;
}

bool Ros1Stream::message_of(const Record& r, Message& m) {
  if (r.op == kConnection) add_connection_record(r);
  if (r.op != kMessageData) return false;
  const auto id = field<std::uint32_t>(r.fields, "conn");
  const auto time = field<std::uint64_t>(r.fields, "time");
  if (!id || !time) return false;
  const auto c = conns_.find(*id);
  if (c == conns_.end()) return false;
  m.connection = c->second;
  m.receive_ns = static_cast<std::int64_t>((*time & 0xFFFFFFFFu) * 1000000000ull + (*time >> 32));
  m.data = r.data;
  m.index = messages_++;
  return true;
}

bool Ros1Stream::next(Message& m) {
  Record r;
  for (;;) {
    while (in_chunk_ && chunk_pos_ < chunk_.size()) {
      Cursor c(std::string_view(chunk_).substr(chunk_pos_));
      if (!parse_record(c, r)) {
        stop(
            fmt::format("{}: the chunk at byte {} is damaged (a record in it is cut or "
                        "malformed); read the {} messages before it",
                        file_.path(), chunk_at_, messages_));
        return false;
      }
      chunk_pos_ += c.pos();
      if (message_of(r, m)) return true;
    }
    in_chunk_ = false;
    if (done_) return false;
    if (plan_.empty()) {
      if (next_linear(m)) return true;
      continue;
    }
    if (plan_pos_ == plan_.size()) return false;
    const std::uint64_t at = plan_[plan_pos_++];
    std::uint64_t next_at = 0;
    if (!read_record(at, record_, r, next_at) || r.op != kChunk) {
      stop(
          fmt::format("{}: the chunk at byte {} (from the index) is damaged; read the {} "
                      "messages before it",
                      file_.path(), at, messages_));
      return false;
    }
    pos_ = std::max(pos_, next_at);
    open_chunk(r, at);
  }
}

// Front to back without an index: chunks, and the top-level messages of a chunk whose
// writer crashed before it could compress it (rosbag then leaves size 0 and the records
// after the chunk header).
bool Ros1Stream::next_linear(Message& m) {
  if (pos_ >= file_.size()) {
    done_ = true;
    return false;
  }
  Record r;
  std::uint64_t next_at = 0;
  if (!read_record(pos_, record_, r, next_at)) {
    stop(fmt::format("{}: cut short or damaged at byte {} of {}; read the {} messages before it",
                     file_.path(), pos_, file_.size(), messages_));
    return false;
  }
  const std::uint64_t at = pos_;
  pos_ = next_at;
  if (r.op == kChunk) {
    if (!r.data.empty()) open_chunk(r, at);
    return false;
  }
  return message_of(r, m);
}

std::vector<Connection> Ros1Stream::catalog() {
  if (!plan_.empty()) return connections_;  // the index named them all
  Ros1Stream fresh(file_.path());
  return catalog_by_reading(fresh);
}

}  // namespace

std::unique_ptr<MessageStream> open_ros1(const std::string& path) {
  return std::make_unique<Ros1Stream>(path);
}

}  // namespace plumb::io::bag
