#pragma once
// Shared by the libFuzzer targets: what counts as a finding, and a scratch file for readers
// that take a path.
//
// A reader may refuse its input only with plumb's own InputError or DataError (one line a
// user can act on). Anything else escaping it (a YAML or standard-library exception, an
// abort from PLUMB_ENSURE), a crash, a sanitizer report, a hang or runaway memory is a
// finding: the exception is left to propagate, libFuzzer reports it and saves the input.

#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "plumb/core/error.hpp"

namespace plumb::fuzz {

/// A file rewritten with each input (readers that open a path read it). Lives in /dev/shm
/// when there is one, so an iteration costs no disk write; removed at exit.
class ScratchFile {
 public:
  ScratchFile() {
    const char* dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    path_ = std::string(dir) + "/plumb-fuzz-XXXXXX";
    const int fd = mkstemp(path_.data());
    if (fd < 0) std::abort();
    ::close(fd);
  }
  ~ScratchFile() { ::unlink(path_.c_str()); }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  /// Replaces the file's content with `bytes`; returns its path.
  const std::string& write(std::string_view bytes) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_TRUNC | O_CREAT, 0600);
    if (fd < 0) {
      // Not the reader's input at fault: say so before giving up (a descriptor leak in a
      // reader showed up here first, as EMFILE).
      std::perror(path_.c_str());
      std::abort();
    }
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (w <= 0) std::abort();
      done += static_cast<std::size_t>(w);
    }
    ::close(fd);
    return path_;
  }

 private:
  std::string path_;
};

/// Runs `f`, accepting plumb's InputError and DataError as a refusal.
template <typename F>
void refusals_allowed(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const DataError&) {
  }
}

}  // namespace plumb::fuzz
