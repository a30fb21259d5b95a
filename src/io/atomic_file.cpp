#include "plumb/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>

#include "plumb/core/error.hpp"
#include "plumb/io/file_plan.hpp"

namespace plumb::io {
namespace {

// The temporary files open now, for a signal handler to remove: fixed slots written before
// they are published, so the handler reads only whole names (unlink is async-signal-safe).
class TemporaryFiles {
 public:
  static constexpr int kSlots = 64;
  static constexpr std::size_t kMaxName = 4096;

  int add(const std::string& name) {
    if (name.size() >= kMaxName) return -1;
    for (int i = 0; i < kSlots; ++i) {
      int free = kFree;
      if (!state_[i].compare_exchange_strong(free, kFilling)) continue;
      std::memcpy(names_[i].data(), name.c_str(), name.size() + 1);
      state_[i].store(kLive);
      return i;
    }
    return -1;  // more than kSlots at once: that one is not removed on a signal
  }
  void remove(int slot) {
    if (slot >= 0) state_[slot].store(kFree);
  }
  void unlink_all() {
    for (int i = 0; i < kSlots; ++i)
      if (state_[i].load() == kLive) ::unlink(names_[i].data());
  }

 private:
  static constexpr int kFree = 0, kFilling = 1, kLive = 2;
  std::array<std::atomic<int>, kSlots> state_{};
  std::array<std::array<char, kMaxName>, kSlots> names_{};
};

TemporaryFiles& temporaries() {
  static TemporaryFiles t;
  return t;
}

void on_fatal_signal(int sig) {
  temporaries().unlink_all();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// The file a write to `path` lands in: a symbolic link's final target, else `path`.
std::string resolve_links(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_symlink(path, ec)) return path;
  const fs::path target = fs::weakly_canonical(path, ec);
  return ec ? path : target.string();
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (a.empty() || b.empty()) return false;
  return std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec) &&
         std::filesystem::equivalent(a, b, ec);
}

AtomicFile::AtomicFile(std::string path, const std::vector<std::string>& inputs)
    : path_(std::move(path)) {
  if (path_.empty()) throw InputError("an output path is empty; name a file to write");
  for (const auto& in : inputs)
    if (same_file(path_, in))
      throw InputError(fmt::format("{}: refusing to write over an input file", path_));
  if (path_ == kStdStream) {
    file_ = stdout;
    through_ = is_stdout_ = true;
    return;
  }
  target_ = resolve_links(path_);
  struct stat st {};
  if (::stat(target_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw InputError(fmt::format("{}: is a directory", path_));
    if (S_ISBLK(st.st_mode))
      throw InputError(fmt::format(
          "{}: is a block device; plumb writes files, character devices, pipes and stdout", path_));
    open_through(target_);
  } else {
    open_temporary(target_);
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

void AtomicFile::fail(const char* what) const {
  throw InputError(fmt::format("{}: {}: {}", path_, what, std::strerror(errno)));
}

// A device or pipe is written as it is: a rename would replace the node with a file.
void AtomicFile::open_through(const std::string& target) {
  const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) fail("cannot open for writing");
  file_ = fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    fail("cannot open for writing");
  }
  through_ = true;
}

void AtomicFile::open_temporary(const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path t(target);
  const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
  // Appended piece by piece: `"." + name + ".XXXXXX"` trips a false -Wstringop-overflow in
  // GCC 12. mkstemp makes the name unique: two commands writing one path never share it.
  std::string name = ".";
  name += t.filename().string();
  name += ".XXXXXX";
  tmp_ = (dir / name).string();
  const int fd = mkstemp(tmp_.data());
  if (fd < 0) {
    tmp_.clear();
    fail("cannot write");
  }
  slot_ = temporaries().add(tmp_);
  ::fchmod(fd, 0644);
  file_ = fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    fail("cannot write");
  }
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr && !is_stdout_) std::fclose(file_);
  if (!committed_ && !tmp_.empty()) std::remove(tmp_.c_str());
  temporaries().remove(slot_);
}

void AtomicFile::write(std::string_view data) {
  if (std::fwrite(data.data(), 1, data.size(), file_) != data.size()) fail("cannot write");
  written_ += data.size();
#if defined(__linux__)
  // A temporary's pages are handed to the disk every 8 MiB as they are written, so that less
  // is left for the fsync at commit (36 -> 26 ms on apply's 40 MB output). A hint: a failure
  // is the fsync's to report.
  constexpr std::uint64_t kPiece = 8 << 20;
  if (!through_ && written_ - flushed_ >= kPiece && std::fflush(file_) == 0) {
    (void)::sync_file_range(fileno(file_), static_cast<off_t>(flushed_),
                            static_cast<off_t>(written_ - flushed_), SYNC_FILE_RANGE_WRITE);
    flushed_ = written_;
  }
#endif
}

void AtomicFile::commit() {
  if (std::fflush(file_) != 0) fail("cannot write");
  if (through_) {
    if (!is_stdout_ && std::fclose(file_) != 0) fail("cannot write");
    file_ = nullptr;
    committed_ = true;
    return;
  }
  if (::fsync(fileno(file_)) != 0) fail("cannot write");
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) fail("cannot write");
  if (std::rename(tmp_.c_str(), target_.c_str()) != 0) fail("cannot rename into place");
  committed_ = true;
}

void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs) {
  AtomicFile file(path, inputs);
  file.write(content);
  file.commit();
}

void remove_temporary_files_on_signals() {
  (void)temporaries();  // made before any handler can run
  struct sigaction sa {};
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(sig, &sa, nullptr);
}

}  // namespace plumb::io
