#include "plumb/io/file_plan.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <optional>

#include "plumb/core/error.hpp"

namespace plumb::io {
namespace {

// A file's identity: device and inode when it exists (what links share), else the folder's
// canonical path and the name (two spellings of one new file).
struct Identity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string where;

  bool operator==(const Identity& o) const {
    if (exists != o.exists) return false;
    return exists ? dev == o.dev && ino == o.ino : where == o.where;
  }
};

std::optional<Identity> stat_identity(int fd_or_minus, const std::string& path) {
  struct stat st {};
  const int rc = fd_or_minus >= 0 ? ::fstat(fd_or_minus, &st) : ::stat(path.c_str(), &st);
  if (rc != 0) return std::nullopt;
  Identity id;
  id.exists = true;
  id.dev = st.st_dev;
  id.ino = st.st_ino;
  return id;
}

// Only regular files can be clobbered by a rename; two outputs on one character device or
// FIFO (`/dev/null` twice) write through to it and lose nothing of an input.
bool is_regular(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

Identity output_identity(const std::string& path) {
  if (auto id = stat_identity(-1, path)) return *id;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const fs::path canon = fs::weakly_canonical(dir, ec);
  Identity id;
  id.where = ((ec ? dir : canon) / p.filename()).string();
  return id;
}

void check_output_path(const OutputPath& out) {
  if (out.path.empty())
    throw InputError(fmt::format("{}: the path is empty; name a file to write", out.what));
  if (out.path == kStdStream) return;
  std::error_code ec;
  if (std::filesystem::is_directory(out.path, ec))
    throw InputError(fmt::format("{}: is a directory; {} must be a file", out.path, out.what));
}

}  // namespace

void check_file_plan(const std::vector<std::string>& inputs,
                     const std::vector<OutputPath>& outputs) {
  std::vector<std::pair<std::string, Identity>> read;
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    const bool is_stdin = in == kStdStream;
    if (auto id = stat_identity(is_stdin ? STDIN_FILENO : -1, in))
      read.emplace_back(is_stdin ? std::string("standard input") : in, *id);
  }
  std::vector<std::pair<const OutputPath*, Identity>> written;
  for (const auto& out : outputs) {
    check_output_path(out);
    if (out.path == kStdStream) {
      for (const auto& [o, id] : written)
        if (o->path == kStdStream)
          throw InputError(
              fmt::format("standard output is named for two outputs ({} and {}); give one a file",
                          o->what, out.what));
      written.emplace_back(&out, Identity{});
      continue;
    }
    const Identity id = output_identity(out.path);
    if (id.exists)
      for (const auto& [name, in] : read)
        if (in == id)
          throw InputError(fmt::format(
              "{}: refusing to write over an input file ({}{} would replace it)", out.path,
              name == out.path ? std::string() : fmt::format("read as {}; ", name), out.what));
    const bool through = id.exists && !is_regular(out.path);
    for (const auto& [o, other] : written)
      if (o->path != kStdStream && other == id && !through)
        throw InputError(
            fmt::format("{}: named for two outputs ({} and {}); give each its own file", out.path,
                        o->what, out.what));
    written.emplace_back(&out, id);
  }
}

}  // namespace plumb::io
