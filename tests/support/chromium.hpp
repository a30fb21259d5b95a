#pragma once
// Headless Chromium (Debian's `chromium`) for the browser tests: found on PATH, run with a
// fresh profile and a proxy on a closed local port, so a page that reaches for the network
// fails at once.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "support/test_support.hpp"

namespace plumb::test {

/// The chromium executable on PATH, or empty.
inline std::string find_chromium() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    for (const char* name : {"chromium", "chromium-browser"}) {
      const auto p = std::filesystem::path(dir) / name;
      if (std::filesystem::exists(p)) return p.string();
    }
  return {};
}

/// Which addresses a page may load from besides its own file.
enum class PageNetwork { kNone, kLoopback };

/// Runs chromium headless on `url` with `flags`; returns stdout (and fails the test on a
/// non-zero exit). kNone sends loopback through the closed proxy too (`<-loopback>`).
inline std::string run_chromium(const std::string& exe, const TempDir& dir,
                                const std::string& flags, const std::string& url,
                                PageNetwork network) {
  static int run = 0;
  const std::string profile = dir.path(fmt::format("profile-{}", run++));
  std::filesystem::create_directory(profile);
  const std::string out = dir.path("chromium.out"), err = dir.path("chromium.err");
  const std::string cmd = fmt::format(
      "timeout 120 '{}' --headless --no-sandbox --disable-gpu --user-data-dir='{}' "
      "--proxy-server=127.0.0.1:9 {} --no-first-run --disable-extensions "
      "--disable-background-networking --hide-scrollbars {} '{}' >'{}' 2>'{}' </dev/null",
      exe, profile, network == PageNetwork::kNone ? "--proxy-bypass-list='<-loopback>'" : "", flags,
      url, out, err);
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n"
                                                             << slurp(err).substr(0, 2000);
  return slurp(out);
}

}  // namespace plumb::test
