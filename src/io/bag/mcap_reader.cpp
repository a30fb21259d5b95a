// MCAP (https://mcap.dev/spec): records `u8 opcode | u64 length | content`, messages either
// top-level or inside chunks (zstd, LZ4 frame or none). Read front to back without the
// summary, so a file cut short by a crash still reads up to its last whole record; the
// summary is read only to list channels that never carried a message.

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>
#include <unordered_map>

#include "io/bag/bag_stream.hpp"
#include "plumb/core/error.hpp"

namespace plumb::io::bag {
namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kStatistics = 0x0B,
  kDataEnd = 0x0F,
};

struct Schema {
  std::string name, encoding, data;
};

class McapStream : public MessageStream {
 public:
  explicit McapStream(const std::string& path) : file_(path) {
    std::string head;
    if (!file_.read(0, kMagic.size(), head) || head != kMagic)
      throw InputError(fmt::format("{}: not an MCAP file (no MCAP magic at its start)", path));
    pos_ = kMagic.size();
  }

  bool next(Message& m) override {
    for (;;) {
      if (in_chunk_ && next_in_chunk(m)) return true;
      in_chunk_ = false;
      if (done_) return false;
      if (!next_top_level(m)) continue;
      return true;
    }
  }

  std::vector<Connection> catalog() override;
  [[nodiscard]] std::uint64_t expected_messages(const std::string& topic) const override {
    // A corrupt summary is no reason to allocate: a message takes some bytes of the file.
    const auto it = expected_.find(topic);
    return it == expected_.end() ? 0 : std::min(it->second, file_.size() / 8);
  }
  [[nodiscard]] std::uint64_t bytes_read() const override { return pos_; }
  [[nodiscard]] std::uint64_t total_bytes() const override { return file_.size(); }
  [[nodiscard]] std::string describe() const override {
    std::string c;
    for (const auto& k : compressions_) c += (c.empty() ? "" : ", ") + k;
    return fmt::format("MCAP ({} chunks)", c.empty() ? "no" : c);
  }

 private:
  // One record at the top level; true when it was a message (then in `m`).
  bool next_top_level(Message& m);
  bool next_in_chunk(Message& m);
  // A record of the data section or a chunk: schema, channel or message.
  bool handle(std::uint8_t op, std::string_view content, Message& m, std::uint64_t at);
  void open_chunk(std::string_view content, std::uint64_t at);
  void stop(std::string why) {
    done_ = true;
    if (damage_.empty()) damage_ = std::move(why);
  }

  File file_;
  std::uint64_t pos_ = 0;
  bool done_ = false;
  std::string record_, chunk_;
  bool in_chunk_ = false;
  std::size_t chunk_pos_ = 0;
  std::uint64_t chunk_at_ = 0;
  std::unordered_map<std::uint16_t, Schema> schemas_;
  std::unordered_map<std::uint16_t, std::size_t> channels_;
  std::set<std::string> compressions_;
  std::uint64_t messages_ = 0;
  std::map<std::string, std::uint64_t> expected_;  // messages per topic, by the summary
};

// The summary's per-channel message counts (a Statistics record), by topic.
void count_by_topic(std::string_view statistics, const std::vector<Connection>& connections,
                    const std::unordered_map<std::uint16_t, std::size_t>& channels,
                    std::map<std::string, std::uint64_t>& out) {
  Cursor c(statistics);
  c.get<std::uint64_t>();                              // message count
  c.get<std::uint16_t>();                              // schema count
  for (int k = 0; k < 4; ++k) c.get<std::uint32_t>();  // channel ... chunk counts
  c.get<std::uint64_t>();                              // start and end times
  c.get<std::uint64_t>();
  Cursor counts(c.str32());
  while (counts.ok() && counts.left() >= 10) {
    const auto id = counts.get<std::uint16_t>();
    const auto n = counts.get<std::uint64_t>();
    if (const auto ch = channels.find(id); ch != channels.end())
      out[connections[ch->second].topic] += n;
  }
}

bool McapStream::next_top_level(Message& m) {
  const std::uint64_t size = file_.size();
  std::string head;
  if (size - pos_ < 9 || !file_.read(pos_, 9, head)) {
    stop(fmt::format(
        "{}: cut short at byte {} of {} without its data-end record (a recording that did "
        "not finish); read the {} messages before it",
        file_.path(), pos_, size, messages_));
    return false;
  }
  Cursor c(head);
  const auto op = c.get<std::uint8_t>();
  const auto len = c.get<std::uint64_t>();
  const std::uint64_t at = pos_;
  if (len > size - pos_ - 9) {
    stop(fmt::format(
        "{}: cut short: the record at byte {} (opcode 0x{:02x}, {} bytes) runs past the end "
        "of the file ({} bytes); read the {} messages before it",
        file_.path(), at, op, len, size, messages_));
    return false;
  }
  pos_ += 9 + len;
  if (op == kDataEnd) {
    done_ = true;
    return false;
  }
  if (op == 0x00) {
    stop(fmt::format("{}: invalid record (opcode 0) at byte {}; read the {} messages before it",
                     file_.path(), at, messages_));
    return false;
  }
  if (op != kSchema && op != kChannel && op != kMessage && op != kChunk) return false;
  if (!file_.read(at + 9, len, record_)) {
    stop(fmt::format("{}: read error at byte {}", file_.path(), at));
    return false;
  }
  if (op == kChunk) {
    open_chunk(record_, at);
    return false;
  }
  return handle(op, record_, m, at);
}

void McapStream::open_chunk(std::string_view content, std::uint64_t at) {
  Cursor c(content);
  c.get<std::uint64_t>();  // message start and end times: the messages carry their own
  c.get<std::uint64_t>();
  const auto uncompressed_size = c.get<std::uint64_t>();
  const auto crc = c.get<std::uint32_t>();
  const std::string compression(c.str32());
  const auto records_len = c.get<std::uint64_t>();
  const std::string_view records = c.bytes(records_len);
  if (!c.ok()) {
    stop(fmt::format("{}: the chunk at byte {} is malformed; read the {} messages before it",
                     file_.path(), at, messages_));
    return;
  }
  bool ok = true;
  if (compression.empty()) {
    chunk_.assign(records);
    ok = chunk_.size() == uncompressed_size;
  } else if (compression == "zstd") {
    ok = zstd_decompress(records, uncompressed_size, chunk_);
  } else if (compression == "lz4") {
    ok = lz4f_decompress(records, uncompressed_size, chunk_);
  } else {
    stop(
        fmt::format("{}: the chunk at byte {} is compressed with '{}', which plumb does not "
                    "read (zstd, lz4 or none); read the {} messages before it",
                    file_.path(), at, compression, messages_));
    return;
  }
  if (!ok || (crc != 0 && crc32(chunk_) != crc)) {
    stop(fmt::format("{}: the chunk at byte {} is damaged ({}); read the {} messages before it",
                     file_.path(), at, ok ? "CRC mismatch" : "does not decompress", messages_));
    return;
  }
  compressions_.insert(compression.empty() ? "uncompressed" : compression);
  in_chunk_ = true;
  chunk_pos_ = 0;
  chunk_at_ = at;
}

bool McapStream::next_in_chunk(Message& m) {
  while (chunk_pos_ < chunk_.size()) {
    Cursor c(std::string_view(chunk_).substr(chunk_pos_));
    const auto op = c.get<std::uint8_t>();
    const auto len = c.get<std::uint64_t>();
    const std::string_view content = c.bytes(len);
    if (!c.ok()) {
      stop(fmt::format(
          "{}: the chunk at byte {} is damaged (a record runs past its end); read the {} "
          "messages before it",
          file_.path(), chunk_at_, messages_));
      return false;
    }
    chunk_pos_ += 9 + len;
    if (handle(op, content, m, chunk_at_)) return true;
    if (done_) return false;
  }
  return false;
}

bool McapStream::handle(std::uint8_t op, std::string_view content, Message& m, std::uint64_t at) {
  Cursor c(content);
  if (op == kSchema) {
    const auto id = c.get<std::uint16_t>();
    Schema s{std::string(c.str32()), std::string(c.str32()), std::string(c.str32())};
    if (c.ok() && id != 0) schemas_.try_emplace(id, std::move(s));
    return false;
  }
  if (op == kChannel) {
    const auto id = c.get<std::uint16_t>();
    const auto schema_id = c.get<std::uint16_t>();
    Connection conn;
    conn.topic = c.str32();
    conn.encoding_name = c.str32();
    if (!c.ok() || channels_.count(id)) return false;
    if (auto s = schemas_.find(schema_id); s != schemas_.end()) {
      conn.type = s->second.name;
      if (s->second.encoding == "ros2msg" || s->second.encoding == "ros1msg")
        conn.definition = s->second.data;
    }
    conn.encoding = conn.encoding_name == "cdr"    ? Encoding::kCdr
                    : conn.encoding_name == "ros1" ? Encoding::kRos1
                                                   : Encoding::kOther;
    channels_[id] = add_connection(std::move(conn));
    return false;
  }
  if (op != kMessage) return false;
  const auto channel = c.get<std::uint16_t>();
  c.get<std::uint32_t>();  // sequence
  const auto log_time = c.get<std::uint64_t>();
  c.get<std::uint64_t>();  // publish time
  if (!c.ok()) {
    stop(
        fmt::format("{}: a message record near byte {} is too short; read the {} messages "
                    "before it",
                    file_.path(), at, messages_));
    return false;
  }
  const auto ch = channels_.find(channel);
  if (ch == channels_.end()) return false;  // a channel never declared: nothing to read it as
  m.connection = ch->second;
  m.receive_ns = static_cast<std::int64_t>(log_time);
  m.data = c.bytes(c.left());
  m.index = messages_++;
  return true;
}

std::vector<Connection> McapStream::catalog() {
  // The summary holds a copy of every schema and channel, also of channels that carried no
  // message (the data section declares those nowhere); without one (or cut off), read through.
  auto by_reading = [this] {
    McapStream fresh(file_.path());
    return catalog_by_reading(fresh);
  };
  const std::uint64_t size = file_.size();
  std::string tail;
  if (size < 8 + 29 + 8 || !file_.read(size - 37, 37, tail) || tail.substr(29) != kMagic)
    return by_reading();
  Cursor f(std::string_view(tail).substr(0, 29));
  if (f.get<std::uint8_t>() != kFooter || f.get<std::uint64_t>() != 20) return by_reading();
  const auto summary_start = f.get<std::uint64_t>();
  if (summary_start < 8 || summary_start >= size - 37) return by_reading();
  std::string summary;
  if (!file_.read(summary_start, size - 37 - summary_start, summary)) return by_reading();
  McapStream reader(file_.path());  // a second parser for the summary's records
  Cursor c(summary);
  Message unused;
  std::string_view statistics;
  while (c.left() >= 9) {
    const auto op = c.get<std::uint8_t>();
    const std::string_view content = c.bytes(c.get<std::uint64_t>());
    if (!c.ok()) break;
    if (op == kSchema || op == kChannel) reader.handle(op, content, unused, summary_start);
    if (op == kStatistics) statistics = content;
  }
  if (reader.connections().empty()) return by_reading();
  if (!statistics.empty())
    count_by_topic(statistics, reader.connections(), reader.channels_, expected_);
  return reader.connections();
}

}  // namespace

std::unique_ptr<MessageStream> open_mcap(const std::string& path) {
  return std::make_unique<McapStream>(path);
}

}  // namespace plumb::io::bag
