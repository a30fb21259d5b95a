#pragma once
/// @file
/// An ArduPilot DataFlash log (`.BIN`) read front to back, one message at a time, in bounded
/// memory (one buffer and the formats). Each message is 0xA3 0x95, a type byte and a payload
/// whose layout an FMT message (type 128) gave earlier: the reader takes in FMT, and the units
/// and multipliers of FMTU, UNIT and MULT, as they come, and hands out every other message
/// with its format. Bytes between messages that are not a header are skipped up to the next
/// 0xA3 0x95 (counted); a message of a type no FMT has described is skipped the same way
/// (counted); a message cut short ends the reading, and damage() says where. A malformed FMT
/// throws InputError naming the file, the byte offset and the field. See docs/drone_logs.md.

#include <array>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace plumb::io {

/// One field of a DataFlash format: its format character, name (label), where it lies in the
/// payload and, when an FMTU message gave them, its unit and multiplier.
struct DataflashField {
  char code = 'B';         ///< the format character ('f', 'Q', 'c', ...)
  std::string name;        ///< the label ("TimeUS", "GyrX")
  std::size_t offset = 0;  ///< from the start of the payload (after the 3 header bytes) [bytes]
  std::size_t bytes = 0;   ///< [bytes]
  double scale = 1.0;   ///< what the stored integer is multiplied by (0.01 for 'c', 1e-7 for 'L')
  bool numeric = true;  ///< false for the text ('n', 'N', 'Z') and array ('a') fields
  std::string unit;     ///< FMTU's unit ("rad/s", "m/s/s", "Gauss"); empty: none given
  double multiplier = std::numeric_limits<double>::quiet_NaN();  ///< FMTU's; NaN: none given
};

/// A message format, from an FMT message.
struct DataflashFormat {
  std::uint8_t type = 0;
  std::size_t length = 0;  ///< the whole message, the 3 header bytes included [bytes]
  std::string name;        ///< "IMU", "ACC", "PARM"
  std::string format;      ///< the format characters ("QBffffffIIfBBHH")
  std::vector<DataflashField> fields;

  /// The field named `name`, or nullptr.
  [[nodiscard]] const DataflashField* find(std::string_view name) const;
};

/// One message; `payload` stays valid until the next call to next().
struct DataflashMessage {
  const DataflashFormat* format = nullptr;
  std::string_view payload;       ///< after the 3 header bytes
  std::uint64_t file_offset = 0;  ///< where its header starts [bytes]
  std::uint64_t index = 0;        ///< 0-based count of messages handed out

  /// A numeric field's value as a double, the format's scale applied ('c' divided by 100);
  /// NaN for a text or array field.
  [[nodiscard]] double number(const DataflashField& f) const;
  /// An unsigned integer field (times) exactly; 0 for a field that is not an integer.
  [[nodiscard]] std::uint64_t integer(const DataflashField& f) const;
  /// A text field without its trailing NULs.
  [[nodiscard]] std::string_view text(const DataflashField& f) const;
};

class DataflashReader {
 public:
  /// Opens `path`; throws InputError naming the file when it does not start with a DataFlash
  /// message header.
  explicit DataflashReader(const std::string& path);
  ~DataflashReader();
  DataflashReader(const DataflashReader&) = delete;
  DataflashReader& operator=(const DataflashReader&) = delete;

  /// The next message other than FMT, FMTU, UNIT and MULT; false at the end or at damage.
  bool next(DataflashMessage& m);

  [[nodiscard]] const std::string& path() const { return path_; }
  /// The format of a type, or nullptr when no FMT has described it (yet).
  [[nodiscard]] const DataflashFormat* format(std::uint8_t type) const {
    return formats_[type].get();
  }
  /// Bytes skipped between messages (not a message header), the places they were skipped at,
  /// and where the first was.
  [[nodiscard]] std::uint64_t garbage_bytes() const { return garbage_bytes_; }
  [[nodiscard]] std::uint64_t garbage_places() const { return garbage_places_; }
  [[nodiscard]] std::uint64_t first_garbage_at() const { return first_garbage_at_; }
  /// Messages of a type no FMT had described, skipped; where the first was.
  [[nodiscard]] std::uint64_t unknown_messages() const { return unknown_; }
  [[nodiscard]] std::uint64_t first_unknown_at() const { return first_unknown_at_; }
  [[nodiscard]] int first_unknown_type() const { return first_unknown_type_; }
  /// FMTU messages taken (units stated per field).
  [[nodiscard]] std::uint64_t unit_messages() const { return fmtu_; }
  /// Where and why reading stopped early; empty when read to the end.
  [[nodiscard]] const std::string& damage() const { return damage_; }
  /// One line of what was skipped (garbage, unknown types) and where; empty when nothing was.
  [[nodiscard]] std::string skipped_summary() const;
  [[nodiscard]] std::uint64_t bytes_read() const { return pos_; }
  [[nodiscard]] std::uint64_t total_bytes() const { return size_; }

 private:
  bool fill(std::size_t n);
  [[nodiscard]] std::size_t available() const { return buf_end_ - buf_begin_; }
  void consume(std::size_t n);
  bool skip_to_header(bool counted_as_garbage);
  void take_fmt(std::string_view payload, std::uint64_t offset);
  void take_fmtu(const DataflashMessage& m);
  void take_unit(const DataflashMessage& m);
  void take_mult(const DataflashMessage& m);
  void apply_units(DataflashFormat& f);
  void reapply_units();

  struct Units {  // one FMTU: the unit and multiplier ids, per field
    std::string units, mults;
    bool given = false;
  };

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0, pos_ = 0;
  std::vector<char> buf_;
  std::size_t buf_begin_ = 0, buf_end_ = 0;
  std::array<std::unique_ptr<DataflashFormat>, 256> formats_;
  std::vector<std::unique_ptr<DataflashFormat>> retired_;  // replaced formats, still pointed to
  std::array<Units, 256> units_by_type_;
  std::array<std::string, 256> unit_names_;  // by UNIT id
  std::array<double, 256> mult_values_{};    // by MULT id, NaN: none
  std::uint64_t garbage_bytes_ = 0, garbage_places_ = 0, first_garbage_at_ = 0;
  std::uint64_t unknown_ = 0, first_unknown_at_ = 0, fmtu_ = 0, count_ = 0;
  int first_unknown_type_ = -1;
  std::string damage_;
};

}  // namespace plumb::io
