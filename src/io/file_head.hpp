#pragma once
// The first bytes of a file, for telling its format by them.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace plumb::io {

// Up to `size` of the first bytes of `path` into `out`; how many were read. Only a regular
// file is sniffed (0 otherwise): the first bytes of a pipe, a FIFO or a terminal, once read,
// are gone from the text reader that comes next.
inline std::string_view file_head(const std::string& path, char* out, std::size_t size) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return {};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {};
  const std::size_t n = std::fread(out, 1, size, f);
  std::fclose(f);
  return {out, n};
}

}  // namespace plumb::io
