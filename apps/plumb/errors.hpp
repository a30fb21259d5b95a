#pragma once
// The tool's side of errors: exit codes (documented in the README) and the flag that remedies
// an error, added to the library's message.

#include <exception>
#include <string>
#include <string_view>

#include "plumb/core/error.hpp"

namespace plumb::cli {

/// Process exit codes of the `plumb` tool.
enum class ExitCode : int {
  kOk = 0,           ///< success
  kUsage = 1,        ///< bad command line
  kBadInput = 2,     ///< an input file is malformed or inconsistent
  kUnsupported = 3,  ///< the data cannot support the requested fit
  kInternal = 4,     ///< a bug in plumb
};

/// The exit code for an exception that ended a command.
ExitCode exit_code_of(const std::exception& e);

/// What to pass on the command line for `remedy`, e.g. "pass --rate HZ"; empty for kNone.
std::string_view flag_hint(Remedy remedy);

/// The error's one line as the tool prints it: the library's message, then the flag hint.
std::string message_of(const std::exception& e);

}  // namespace plumb::cli
