#include "io/bag/bag_stream.hpp"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "plumb/core/error.hpp"

namespace plumb::io::bag {

File::File(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::error_code ec;
  size_ = std::filesystem::file_size(path, ec);
  if (ec) {
    std::fclose(f_);
    throw InputError(fmt::format("{}: cannot read its size: {}", path, ec.message()));
  }
}

File::~File() {
  if (f_) std::fclose(f_);
}

bool File::read(std::uint64_t offset, std::size_t n, std::string& out) {
  if (offset > size_ || n > size_ - offset) return false;
  out.resize(n);
  if (n == 0) return true;
  if (fseeko(f_, static_cast<off_t>(offset), SEEK_SET) != 0) return false;
  return std::fread(out.data(), 1, n, f_) == n;
}

std::size_t MessageStream::add_connection(Connection c) {
  connections_.push_back(std::move(c));
  return connections_.size() - 1;
}

std::vector<Connection> catalog_by_reading(MessageStream& fresh) {
  Message m;
  while (fresh.next(m)) {
  }
  return fresh.connections();
}

std::uint32_t crc32(std::string_view data) {
  // zlib's: several GB/s, so checking every chunk costs the reader little.
  uLong c = ::crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < data.size()) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(data.size() - done, 1u << 30));
    c = ::crc32(c, reinterpret_cast<const Bytef*>(data.data() + done), n);
    done += n;
  }
  return static_cast<std::uint32_t>(c);
}

// A declared size beyond this is damage, not data: no chunk of a real bag comes near it, and
// trusting it would let a corrupt length allocate the machine's memory.
constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 31;

bool zstd_decompress(std::string_view in, std::size_t expected, std::string& out) {
  if (expected > kMaxChunkBytes) return false;
  out.resize(expected);
  const std::size_t r = ZSTD_decompress(out.data(), expected, in.data(), in.size());
  return !ZSTD_isError(r) && r == expected;
}

bool lz4f_decompress(std::string_view in, std::size_t expected, std::string& out) {
  if (expected > kMaxChunkBytes) return false;
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return false;
  out.resize(expected);
  std::size_t done_in = 0, done_out = 0;
  bool ok = true;
  while (done_in < in.size()) {
    std::size_t src = in.size() - done_in, dst = out.size() - done_out;
    const std::size_t r =
        LZ4F_decompress(ctx, out.data() + done_out, &dst, in.data() + done_in, &src, nullptr);
    if (LZ4F_isError(r)) {
      ok = false;
      break;
    }
    done_in += src;
    done_out += dst;
    if (r == 0) break;           // frame complete
    if (src == 0 && dst == 0) {  // no progress: output full or input cut
      ok = false;
      break;
    }
  }
  LZ4F_freeDecompressionContext(ctx);
  return ok && done_out == expected;
}

bool bz2_decompress(std::string_view in, std::size_t expected, std::string& out) {
  if (expected > kMaxChunkBytes || in.size() > kMaxChunkBytes) return false;
  out.resize(expected + 1);  // one spare byte: a stream longer than declared is caught
  auto len = static_cast<unsigned int>(out.size());
  const int r = BZ2_bzBuffToBuffDecompress(out.data(), &len, const_cast<char*>(in.data()),
                                           static_cast<unsigned int>(in.size()), 0, 0);
  if (r != BZ_OK || len != expected) return false;
  out.resize(len);
  return true;
}

Kind kind_of(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    namespace fs = std::filesystem;
    if (fs::exists(fs::path(path) / "metadata.yaml", ec)) return Kind::kRosbag2Folder;
    for (const auto& e : fs::directory_iterator(path, ec)) {
      const auto ext = e.path().extension();
      if (ext == ".db3" || ext == ".mcap") return Kind::kRosbag2Folder;
    }
    return Kind::kNotBag;
  }
  // Only a regular file is sniffed: reading the first bytes of a pipe, a FIFO or a terminal
  // would take them from the text reader that comes next (the bag readers seek anyway).
  if (!std::filesystem::is_regular_file(path, ec)) return Kind::kNotBag;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Kind::kNotBag;
  char head[16] = {};
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  std::fclose(f);
  const std::string_view h(head, n);
  if (h.starts_with("#ROSBAG V")) return Kind::kRos1;
  if (h.starts_with("\x89MCAP")) return Kind::kMcap;
  if (h.size() == 16 && h == std::string_view("SQLite format 3\0", 16)) return Kind::kSqlite;
  return Kind::kNotBag;
}

std::unique_ptr<MessageStream> open_stream(const std::string& path) {
  switch (kind_of(path)) {
    case Kind::kRos1:
      return open_ros1(path);
    case Kind::kMcap:
      return open_mcap(path);
    case Kind::kSqlite:
      return open_sqlite(path);
    case Kind::kRosbag2Folder:
      return open_rosbag2_folder(path);
    case Kind::kNotBag:
      break;
  }
  throw InputError(fmt::format("{}: not a ROS 1 bag, an MCAP file or a rosbag2 bag", path));
}

}  // namespace plumb::io::bag
