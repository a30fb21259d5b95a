#pragma once
// SHA-256 (FIPS 180-4), for the content hash of a calibrated log: the store names the bytes a
// session came from, so the same recording added twice, or a file edited since, can be told.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace plumb::history {

class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  /// The digest as 64 lowercase hex digits; the object is spent afterwards.
  std::string hex();

 private:
  void block(const unsigned char* p);
  std::array<std::uint32_t, 8> h_;
  std::array<unsigned char, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;  // bytes
};

/// The SHA-256 of `bytes` in hex.
std::string sha256_hex(std::string_view bytes);

}  // namespace plumb::history
