#pragma once
/// @file
/// An output file that appears whole or not at all: written to a temporary file in the
/// target's folder and renamed into place by commit(); dropped if never committed (an error
/// half-way leaves no half-written output).

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace plumb::io {

class AtomicFile {
 public:
  /// Opens a temporary file beside `path`. Throws InputError when `path` is one of `inputs`
  /// (the input is never written over) or cannot be created.
  AtomicFile(std::string path, const std::vector<std::string>& inputs = {});
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view data);
  /// Flushes, syncs and renames into place; throws InputError on failure.
  void commit();

 private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

/// Writes `content` to `path` through an AtomicFile: a reader never sees half a file. Refuses
/// (InputError) when `path` is one of `inputs`.
void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs = {});

/// True when `a` and `b` name the same existing file.
bool same_file(const std::string& a, const std::string& b);

}  // namespace plumb::io
