#pragma once
/// @file
/// What a command reads and writes, checked before any work: no output is one of the inputs
/// (through symbolic and hard links too, and standard input's file), and no two outputs are
/// one file. AtomicFile checks its own output against its inputs again when it opens; this is
/// the check over all of a command's files at once, so a clash is refused before anything is
/// read or written.

#include <string>
#include <vector>

namespace plumb::io {

/// An output a command will write: what it is (for messages, e.g. "the calibration") and its
/// path ("-" for standard output).
struct OutputPath {
  std::string what;
  std::string path;
};

/// The path that stands for standard input and standard output.
inline constexpr const char* kStdStream = "-";

/// Throws InputError when an output path is empty, names a folder, is the file of an input
/// (`inputs`: paths; "-" for standard input, whose file is compared when it is one), or is the
/// file of another output. Empty input paths are ignored (optional inputs not given).
void check_file_plan(const std::vector<std::string>& inputs,
                     const std::vector<OutputPath>& outputs);

}  // namespace plumb::io
