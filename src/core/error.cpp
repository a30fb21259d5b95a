#include "plumb/core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace plumb {

DataError about(const std::string& source, const DataError& e) {
  const std::string what = e.what();
  if (source.empty() || what.starts_with(source)) return e;
  return DataError(source + ": " + what, e.remedy());
}

void ensure_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "plumb: internal error: %s:%d: PLUMB_ENSURE(%s) failed: %s\n", file, line,
               expr, msg.c_str());
  std::abort();
}

}  // namespace plumb
