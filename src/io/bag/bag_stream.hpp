#pragma once
// The bag readers' common shape (internal): a stream of raw messages, each naming its
// connection (topic, type, encoding, message definition), read from a ROS 1 bag, an MCAP
// file or a rosbag2 sqlite3 database. Decoding the messages is ros_messages.hpp's job;
// choosing topics and building an ImuLog or rows is bag.cpp's.

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace plumb::io::bag {

/// How a connection's messages are serialised.
enum class Encoding { kCdr, kRos1, kOther };

/// A topic as one writer declared it (a ROS 1 connection, an MCAP channel, a rosbag2 topic).
struct Connection {
  std::string topic;
  std::string type;           ///< as written: "sensor_msgs/Imu" or "sensor_msgs/msg/Imu"
  std::string encoding_name;  ///< "cdr", "ros1", ... as written
  Encoding encoding = Encoding::kOther;
  std::string definition;  ///< the .msg text carried in the file; empty if none
};

/// One message; `data` stays valid until the next call to next().
struct Message {
  std::size_t connection = 0;   ///< index into MessageStream::connections()
  std::int64_t receive_ns = 0;  ///< the recorder's time (ROS 1 record time, MCAP log_time)
  std::string_view data;
  std::uint64_t index = 0;  ///< 0-based count of messages handed out (for messages)
};

/// Messages in file order (within a ROS 1 bag's chunks: by time when the index says how).
class MessageStream {
 public:
  virtual ~MessageStream() = default;
  /// Connections seen so far (all of them once next() returned false); indices are stable.
  [[nodiscard]] const std::vector<Connection>& connections() const { return connections_; }
  /// The next message; false at the end or at damage (then damage() says where).
  virtual bool next(Message& m) = 0;
  /// Where and why reading stopped early ("cut short at byte 5979 of 11959 ..."); empty
  /// when the file was read to its end.
  [[nodiscard]] const std::string& damage() const { return damage_; }
  /// Every connection the file declares, from its index or summary when it has one, else by
  /// reading it through (a fresh stream; this one is not moved).
  [[nodiscard]] virtual std::vector<Connection> catalog() = 0;
  /// The messages on `topic` by the file's summary (read by catalog()), for reserving
  /// memory; 0 when unknown.
  [[nodiscard]] virtual std::uint64_t expected_messages(const std::string& /*topic*/) const {
    return 0;
  }
  [[nodiscard]] virtual std::uint64_t bytes_read() const = 0;
  [[nodiscard]] virtual std::uint64_t total_bytes() const = 0;
  /// "ROS 1 bag (bz2 chunks)", "MCAP (zstd chunks)", ... once something was read.
  [[nodiscard]] virtual std::string describe() const = 0;

 protected:
  std::size_t add_connection(Connection c);
  std::vector<Connection> connections_;
  std::string damage_;
};

/// Reads every connection by streaming the whole file.
std::vector<Connection> catalog_by_reading(MessageStream& fresh);

/// What kind of file a path holds, from its first bytes (or a folder).
enum class Kind { kNotBag, kRos1, kMcap, kSqlite, kRosbag2Folder };
Kind kind_of(const std::string& path);

std::unique_ptr<MessageStream> open_ros1(const std::string& path);
std::unique_ptr<MessageStream> open_mcap(const std::string& path);
std::unique_ptr<MessageStream> open_sqlite(const std::string& path);
/// A rosbag2 folder (metadata.yaml, or its .db3/.mcap files alone), its files in order.
std::unique_ptr<MessageStream> open_rosbag2_folder(const std::string& path);
/// Any of the above, by kind_of.
std::unique_ptr<MessageStream> open_stream(const std::string& path);

/// A file read at offsets, with its size; throws InputError naming the file.
class File {
 public:
  explicit File(const std::string& path);
  ~File();
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  /// Reads `n` bytes at `offset` into `out`; false if the file ends first.
  bool read(std::uint64_t offset, std::size_t n, std::string& out);
  [[nodiscard]] std::uint64_t size() const { return size_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::uint64_t size_ = 0;
};

/// Little-endian reads from a byte range, bounds checked: ok() turns false past the end.
class Cursor {
 public:
  explicit Cursor(std::string_view d) : d_(d) {}
  template <typename T>
  T get() {
    T v{};
    if (pos_ + sizeof(T) > d_.size()) {
      ok_ = false;
      pos_ = d_.size();
      return v;
    }
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
      unsigned char b[sizeof(T)];
      std::memcpy(b, &v, sizeof(T));
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
      std::memcpy(&v, b, sizeof(T));
    }
    pos_ += sizeof(T);
    return v;
  }
  /// `n` bytes, or empty and ok() false when fewer are left.
  std::string_view bytes(std::uint64_t n) {
    if (n > d_.size() - pos_) {
      ok_ = false;
      pos_ = d_.size();
      return {};
    }
    std::string_view r = d_.substr(pos_, n);
    pos_ += n;
    return r;
  }
  /// A u32-length-prefixed string.
  std::string_view str32() { return bytes(get<std::uint32_t>()); }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] std::size_t pos() const { return pos_; }
  [[nodiscard]] std::size_t left() const { return d_.size() - pos_; }

 private:
  std::string_view d_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// CRC-32 as zlib computes it (reflected 0xEDB88320), what MCAP's CRC fields hold.
std::uint32_t crc32(std::string_view data);

/// Decompressors; false on a corrupt stream or a size other than `expected` (0: unknown for
/// lz4/bz2 frames, then grown as needed up to `limit`).
bool zstd_decompress(std::string_view in, std::size_t expected, std::string& out);
bool lz4f_decompress(std::string_view in, std::size_t expected, std::string& out);
bool bz2_decompress(std::string_view in, std::size_t expected, std::string& out);

}  // namespace plumb::io::bag
