#include "plumb/core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace plumb {

void ensure_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "plumb: internal error: %s:%d: PLUMB_ENSURE(%s) failed: %s\n", file, line,
               expr, msg.c_str());
  std::abort();
}

}  // namespace plumb
