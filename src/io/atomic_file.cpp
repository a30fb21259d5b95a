#include "plumb/io/atomic_file.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "plumb/core/error.hpp"

namespace plumb::io {

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (a.empty() || b.empty()) return false;
  return std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec) &&
         std::filesystem::equivalent(a, b, ec);
}

AtomicFile::AtomicFile(std::string path, const std::vector<std::string>& inputs)
    : path_(std::move(path)) {
  namespace fs = std::filesystem;
  for (const auto& in : inputs)
    if (same_file(path_, in))
      throw InputError(fmt::format("{}: refusing to write over an input file", path_));
  const fs::path target(path_);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // Appended piece by piece: `"." + name + ".XXXXXX"` trips a false -Wstringop-overflow in
  // GCC 12.
  std::string name = ".";
  name += target.filename().string();
  name += ".XXXXXX";
  tmp_ = (dir / name).string();
  const int fd = mkstemp(tmp_.data());
  if (fd < 0) throw InputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  ::fchmod(fd, 0644);
  file_ = fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    std::remove(tmp_.c_str());
    throw InputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void AtomicFile::write(std::string_view data) {
  if (std::fwrite(data.data(), 1, data.size(), file_) != data.size())
    throw InputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
}

void AtomicFile::commit() {
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0)
    throw InputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw InputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  committed_ = true;
}

void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs) {
  AtomicFile file(path, inputs);
  file.write(content);
  file.commit();
}

}  // namespace plumb::io
