#pragma once
/// @file
/// A PX4 ULog file read front to back, one data message at a time, in bounded memory (one
/// message buffer and the definitions). The header, the flag bits, the format definitions
/// (nested types, arrays, padding), the information and parameter messages (also the
/// multi-part information and the default parameters) are taken in as they come; data
/// messages are handed out with their subscription (topic and multi_id); logged strings
/// (plain and tagged) and dropouts are counted. Appended data (the flag bits' offsets) is
/// read after the main data, as the format's specification says: a message cut by an append
/// point is dropped. A file cut short or damaged is read up to the damage, and damage() says
/// where. The format: https://docs.px4.io/main/en/dev_log/ulog_file_format.html.

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace plumb::io {

/// The base types a ULog field can have.
enum class UlogType : std::uint8_t {
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat,
  kDouble,
  kBool,
  kChar,
  kNested,  ///< another format, by name
};

struct UlogFormat;

/// One field of a format: `float[3] gyro_rad` is type kFloat, name gyro_rad, array 3.
struct UlogField {
  UlogType type = UlogType::kUInt8;
  std::string type_name;               ///< as written ("float", "vehicle_imu_status")
  std::string name;                    ///< "_padding0" for padding
  int array = 0;                       ///< element count; 0: not an array
  std::size_t offset = 0;              ///< from the start of the message [bytes]
  std::size_t element_bytes = 0;       ///< of one element [bytes]
  const UlogFormat* nested = nullptr;  ///< kNested: its format

  [[nodiscard]] bool is_padding() const { return name.rfind("_padding", 0) == 0; }
  [[nodiscard]] std::size_t bytes() const { return element_bytes * (array ? array : 1); }
};

/// A message format (`F` message): the fields in the order they are stored.
struct UlogFormat {
  std::string name;
  std::vector<UlogField> fields;
  std::size_t bytes = 0;  ///< the whole message, padding included [bytes]
  bool resolved = false;  ///< offsets and nested sizes known

  /// The field named `name` (a nested one as `parent.child`), or nullptr.
  [[nodiscard]] const UlogField* find(std::string_view name) const;
};

/// A subscription (`A` message): a topic and its instance, under a message id.
struct UlogSubscription {
  std::uint16_t msg_id = 0;
  std::uint8_t multi_id = 0;
  std::string name;
  const UlogFormat* format = nullptr;
};

/// One data message; `bytes` stays valid until the next call to next().
struct UlogData {
  const UlogSubscription* subscription = nullptr;
  std::string_view bytes;         ///< the message body after the msg_id (may omit trailing padding)
  std::uint64_t file_offset = 0;  ///< where its header starts [bytes]
  std::uint64_t index = 0;        ///< 0-based count of data messages handed out

  /// The value of a numeric field (element `i` of an array) as a double; NaN when the field
  /// is absent from this message (a data message may end before trailing fields).
  [[nodiscard]] double number(const UlogField& field, int i = 0) const;
  /// An unsigned integer field (timestamps, device ids) exactly.
  [[nodiscard]] std::uint64_t integer(const UlogField& field, int i = 0) const;
  /// The message's `timestamp` field [us].
  [[nodiscard]] std::uint64_t timestamp_us() const;
};

/// A parameter (`P`) or a default parameter (`Q`): int32_t or float.
struct UlogParameter {
  double value = 0.0;
  bool is_float = false;
};

class UlogReader {
 public:
  /// Opens `path` and reads its header and definitions; throws InputError naming the file
  /// when it is not a ULog or its definitions do not parse.
  explicit UlogReader(const std::string& path);
  ~UlogReader();
  UlogReader(const UlogReader&) = delete;
  UlogReader& operator=(const UlogReader&) = delete;

  /// The next data message; false at the end or at damage (then damage() says where).
  bool next(UlogData& d);

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] int version() const { return version_; }
  /// The header's timestamp [us].
  [[nodiscard]] std::uint64_t start_us() const { return start_us_; }
  [[nodiscard]] const std::map<std::string, std::unique_ptr<UlogFormat>>& formats() const {
    return formats_;
  }
  /// Subscriptions seen so far, by msg_id.
  [[nodiscard]] const std::map<std::uint16_t, UlogSubscription>& subscriptions() const {
    return subscriptions_;
  }
  /// Information (`I`, `M`) as text: strings as they are, numbers printed.
  [[nodiscard]] const std::map<std::string, std::string>& info() const { return info_; }
  /// Parameters: the first value each has (the definitions section), then changes
  /// as the data section sets them (the last one wins).
  [[nodiscard]] const std::map<std::string, UlogParameter>& parameters() const {
    return parameters_;
  }
  /// Default parameters (`Q`): the system defaults (bit 0) and the airframe's (bit 1).
  [[nodiscard]] const std::map<std::string, UlogParameter>& default_parameters() const {
    return defaults_;
  }
  [[nodiscard]] std::uint64_t logged_strings() const { return logged_; }
  [[nodiscard]] std::uint64_t tagged_strings() const { return tagged_; }
  [[nodiscard]] std::uint64_t dropouts() const { return dropouts_; }
  [[nodiscard]] std::uint64_t dropout_ms() const { return dropout_ms_; }
  /// Append points the flag bits name (file offsets, non-zero ones).
  [[nodiscard]] const std::vector<std::uint64_t>& appended_offsets() const { return appended_; }
  /// Messages dropped because they ran across an append point (written when the log was cut).
  [[nodiscard]] std::uint64_t cut_at_append() const { return cut_at_append_; }
  /// Messages of types the format does not define (skipped, as it says to).
  [[nodiscard]] std::uint64_t unknown_messages() const { return unknown_; }
  /// Where and why reading stopped early; empty when read to the end.
  [[nodiscard]] const std::string& damage() const { return damage_; }
  [[nodiscard]] std::uint64_t bytes_read() const { return pos_; }
  [[nodiscard]] std::uint64_t total_bytes() const { return size_; }

 private:
  struct Header {
    std::uint16_t size = 0;
    char type = 0;
  };
  bool read_message(Header& h);
  bool fill(std::size_t n);
  void take_definition(const Header& h);
  void take_flag_bits();
  void take_format(std::string_view text);
  void take_info(std::string_view body, bool multi);
  void take_parameter(std::string_view body, bool is_default);
  void take_subscription(std::string_view body);
  void resolve(UlogFormat& f, int depth);
  void stop(std::string why);
  [[nodiscard]] std::string where() const;

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0, pos_ = 0, msg_offset_ = 0;
  int version_ = 0;
  std::uint64_t start_us_ = 0;
  std::string_view body_;  // the current message's body, in buf_ until the next read
  std::vector<char> buf_;
  std::size_t buf_begin_ = 0, buf_end_ = 0;
  std::map<std::string, std::unique_ptr<UlogFormat>> formats_;
  std::map<std::uint16_t, UlogSubscription> subscriptions_;
  std::map<std::string, std::string> info_;
  std::map<std::string, UlogParameter> parameters_, defaults_;
  std::vector<std::uint64_t> appended_;
  std::size_t next_append_ = 0;
  std::optional<Header> pending_;  // the first data-section message, read with the definitions
  std::uint64_t logged_ = 0, tagged_ = 0, dropouts_ = 0, dropout_ms_ = 0, unknown_ = 0;
  std::uint64_t data_count_ = 0, cut_at_append_ = 0;
  std::string damage_;
  bool ended_ = false;
};

}  // namespace plumb::io
