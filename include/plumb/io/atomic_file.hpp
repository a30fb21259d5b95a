#pragma once
/// @file
/// An output file that appears whole or not at all: written to a temporary file (a unique
/// name) in the target's folder and renamed into place by commit(); dropped if never committed
/// (an error half-way leaves no half-written output) and removed when the process is
/// interrupted (remove_temporary_files_on_signals).
///
/// Only regular files are replaced by the rename. A symbolic link is followed (the file it
/// names is replaced, the link stays); a character device, FIFO or socket (`/dev/null`, a
/// pipe) is written through, and "-" is standard output; a folder or block device is refused.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace plumb::io {

class AtomicFile {
 public:
  /// Opens the temporary file beside `path` (or `path` itself when written through). Throws
  /// InputError when `path` is empty, is one of `inputs` (the input is never written over),
  /// or cannot be created.
  AtomicFile(std::string path, const std::vector<std::string>& inputs = {});
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Throws InputError when the data cannot be written (a full disk: "No space left").
  void write(std::string_view data);
  /// Flushes, syncs and renames into place; throws InputError on failure.
  void commit();

 private:
  void open_through(const std::string& target);
  void open_temporary(const std::string& target);
  [[noreturn]] void fail(const char* what) const;

  std::string path_;    // as given, for messages
  std::string target_;  // the file replaced at commit (the link's target for a link)
  std::string tmp_;     // empty when written through
  std::FILE* file_ = nullptr;
  int slot_ = -1;  // in the registry of temporary files removed on a signal
  std::uint64_t written_ = 0, flushed_ = 0;  // bytes written, and handed to the disk so far
  bool committed_ = false, through_ = false, is_stdout_ = false;
};

/// Writes `content` to `path` through an AtomicFile: a reader never sees half a file. Refuses
/// (InputError) when `path` is one of `inputs`.
void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs = {});

/// True when `a` and `b` name the same existing file.
bool same_file(const std::string& a, const std::string& b);

/// Installs handlers for SIGINT, SIGTERM, SIGHUP and SIGPIPE that remove the temporary files
/// of every AtomicFile not yet committed, then end the process as the signal would have (for
/// programs, such as the CLI; a library user's own handlers are theirs to keep).
void remove_temporary_files_on_signals();

}  // namespace plumb::io
