#pragma once
/// @file
/// Errors in three tiers (see STYLE.md):
///  - a broken contract inside the library aborts through PLUMB_ENSURE;
///  - bad input (a file that cannot be read as asked) throws InputError;
///  - data that cannot support the requested fit throws DataError.
/// Only the command-line tool turns these into exit codes (ExitCode).

#include <stdexcept>
#include <string>

namespace plumb {

/// Process exit codes of the `plumb` tool, documented in the README.
enum class ExitCode : int {
  kOk = 0,           ///< success
  kUsage = 1,        ///< bad command line
  kBadInput = 2,     ///< an input file is malformed or inconsistent
  kUnsupported = 3,  ///< the data cannot support the requested fit
  kInternal = 4,     ///< a bug in plumb
};

/// Base of plumb's own exceptions; what() is one line a user can act on.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  [[nodiscard]] virtual ExitCode exit_code() const { return ExitCode::kInternal; }
};

/// A malformed or inconsistent input: `log.csv:1203: column 'az': not a number: "1.2.3"`.
class InputError : public Error {
 public:
  using Error::Error;
  [[nodiscard]] ExitCode exit_code() const override { return ExitCode::kBadInput; }
};

/// Data that cannot support the fit: too few poses, an unexcited axis, no still start.
class DataError : public Error {
 public:
  using Error::Error;
  [[nodiscard]] ExitCode exit_code() const override { return ExitCode::kUnsupported; }
};

/// `e` with its message starting with `source: ` (the file it is about), unless it already
/// does, so a refusal from deep in a fit still names the log.
[[nodiscard]] DataError about(const std::string& source, const DataError& e);

[[noreturn]] void ensure_failed(const char* expr, const char* file, int line,
                                const std::string& msg);

}  // namespace plumb

/// Checks a contract inside the library; on failure prints the expression and aborts.
#define PLUMB_ENSURE(expr, msg)                                            \
  do {                                                                     \
    if (!(expr)) ::plumb::ensure_failed(#expr, __FILE__, __LINE__, (msg)); \
  } while (false)
