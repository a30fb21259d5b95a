#include "io/bag/bag_stream.hpp"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cstring>
#include <filesystem>

#include "io/file_head.hpp"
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

namespace {

std::uint32_t crc32_zlib(std::uint32_t crc, const char* p, std::size_t n) {
  uLong c = crc;
  std::size_t done = 0;
  while (done < n) {
    const auto k = static_cast<uInt>(std::min<std::size_t>(n - done, 1u << 30));
    c = ::crc32(c, reinterpret_cast<const Bytef*>(p + done), k);
    done += k;
  }
  return static_cast<std::uint32_t>(c);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PLUMB_CRC_CLMUL 1
#define PLUMB_CLMUL_TARGET __attribute__((target("pclmul,sse4.1")))
PLUMB_CLMUL_TARGET inline __m128i load(const char* q) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
}
// `x` carried 128 bits forward (its halves times the two constants of `k`) onto `next`.
PLUMB_CLMUL_TARGET inline __m128i fold(__m128i x, __m128i k, __m128i next) {
  return _mm_xor_si128(
      _mm_xor_si128(_mm_clmulepi64_si128(x, k, 0x00), _mm_clmulepi64_si128(x, k, 0x11)), next);
}

// CRC-32 by carry-less multiplication (Gopal et al., "Fast CRC Computation for Generic
// Polynomials Using PCLMULQDQ", Intel 2009): four 128-bit lanes folded forward 512 bits at a
// time, then into one, then reduced to 32 bits (Barrett). The constants are x^k mod P for
// the reflected polynomial 0xEDB88320; zlib's table code is 2.5 times slower, and an hour
// of a bag at 400 Hz holds 0.5 GB of chunk records to check. `crc` and the result are the
// unconditioned register (no pre/post inversion); `n` >= 64 and a multiple of 16.
PLUMB_CLMUL_TARGET std::uint32_t crc32_clmul(std::uint32_t crc, const char* p, std::size_t n) {
  const __m128i k1k2 = _mm_set_epi64x(0x1c6e41596, 0x154442bd4);
  const __m128i k3k4 = _mm_set_epi64x(0x0ccaa009e, 0x1751997d0);
  const __m128i k5 = _mm_set_epi64x(0, 0x163cd6124);
  const __m128i poly_mu = _mm_set_epi64x(0x1f7011641, 0x1db710641);
  const __m128i mask32 = _mm_set_epi32(0, 0, 0, -1);
  __m128i x[4] = {_mm_xor_si128(load(p), _mm_cvtsi32_si128(static_cast<int>(crc))), load(p + 16),
                  load(p + 32), load(p + 48)};
  p += 64;
  n -= 64;
  for (; n >= 64; n -= 64, p += 64)
    for (int i = 0; i < 4; ++i) x[i] = fold(x[i], k1k2, load(p + 16 * i));
  __m128i r = fold(fold(fold(x[0], k3k4, x[1]), k3k4, x[2]), k3k4, x[3]);
  for (; n >= 16; n -= 16, p += 16) r = fold(r, k3k4, load(p));
  // 128 -> 64 bits (appending the 32 zero bits a CRC implies), then 64 -> 32 (Barrett).
  r = _mm_xor_si128(_mm_srli_si128(r, 8), _mm_clmulepi64_si128(k3k4, r, 0x01));
  r = _mm_xor_si128(_mm_srli_si128(r, 4), _mm_clmulepi64_si128(_mm_and_si128(r, mask32), k5, 0x00));
  __m128i t = _mm_and_si128(_mm_clmulepi64_si128(_mm_and_si128(r, mask32), poly_mu, 0x10), mask32);
  t = _mm_clmulepi64_si128(t, poly_mu, 0x00);
  return static_cast<std::uint32_t>(_mm_extract_epi32(_mm_xor_si128(r, t), 1));
}
#endif

}  // namespace

std::uint32_t crc32(std::string_view data) {
#ifdef PLUMB_CRC_CLMUL
  static const bool clmul = __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse4.1");
  if (clmul && data.size() >= 64) {
    const std::size_t bulk = data.size() / 16 * 16;
    const std::uint32_t c = ~crc32_clmul(~0u, data.data(), bulk);
    return crc32_zlib(c, data.data() + bulk, data.size() - bulk);
  }
#endif
  return crc32_zlib(0, data.data(), data.size());
}

// A declared size beyond this is damage, not data: no chunk of a real bag comes near it, and
// trusting it would let a corrupt length allocate the machine's memory.
constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 31;

namespace {

// Decompresses a frame whose stated size is out of proportion to its input (a zstd frame
// can expand a thousandfold, and a damaged length can claim gigabytes): the output grows
// with what the frame really holds, so a false size costs nothing and a real one its output.
bool zstd_decompress_growing(ZSTD_DCtx* ctx, std::string_view in, std::size_t expected,
                             std::string& out) {
  ZSTD_DCtx_reset(ctx, ZSTD_reset_session_only);
  ZSTD_inBuffer src{in.data(), in.size(), 0};
  out.clear();
  std::size_t size = std::min(expected, std::max<std::size_t>(std::size_t{1} << 20, 4 * in.size()));
  for (;;) {
    const std::size_t have = out.size();
    out.resize(size);
    ZSTD_outBuffer dst{out.data(), out.size(), have};
    const std::size_t r = ZSTD_decompressStream(ctx, &dst, &src);
    out.resize(dst.pos);
    if (ZSTD_isError(r)) return false;
    if (r == 0) return dst.pos == expected;                    // the frame is complete
    if (dst.pos == have && src.pos == src.size) return false;  // input cut
    if (dst.pos == expected) return false;                     // holds more than stated
    size = std::min(expected, 2 * std::max(size, dst.pos));
  }
}

}  // namespace

bool zstd_decompress(std::string_view in, std::size_t expected, std::string& out) {
  if (expected > kMaxChunkBytes) return false;
  // A frame that states its size must state the chunk's.
  const unsigned long long stated = ZSTD_getFrameContentSize(in.data(), in.size());
  if (stated == ZSTD_CONTENTSIZE_ERROR) return false;
  if (stated != ZSTD_CONTENTSIZE_UNKNOWN && stated != expected) return false;
  // One context per thread, kept: a fresh one per chunk costs its allocation every time.
  thread_local const std::unique_ptr<ZSTD_DCtx, std::size_t (*)(ZSTD_DCtx*)> ctx(ZSTD_createDCtx(),
                                                                                 ZSTD_freeDCtx);
  if (!ctx) return false;
  // Sensor chunks compress a few times; far beyond that, decompress as the output comes.
  if (expected > 32 * in.size() + 4096)
    return zstd_decompress_growing(ctx.get(), in, expected, out);
  out.resize(expected);
  const std::size_t r = ZSTD_decompressDCtx(ctx.get(), out.data(), expected, in.data(), in.size());
  return !ZSTD_isError(r) && r == expected;
}

bool lz4f_decompress(std::string_view in, std::size_t expected, std::string& out) {
  // LZ4 cannot expand more than 255-fold (a match length is coded a byte per 255), so a
  // larger stated size is damage.
  if (expected > kMaxChunkBytes || expected > 256 * in.size() + 65536) return false;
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
  char head[16];
  const std::string_view h = file_head(path, head, sizeof head);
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
