#include "support/test_support.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace plumb::test {

TempDir::TempDir() {
  std::random_device::result_type salt = static_cast<unsigned>(::getpid());
  for (int attempt = 0;; ++attempt) {
    dir_ = std::filesystem::temp_directory_path() /
           ("plumb-test-" + std::to_string(salt) + "-" + std::to_string(attempt) + "-" +
            std::to_string(reinterpret_cast<std::uintptr_t>(this) & 0xffffff));
    if (std::filesystem::create_directory(dir_)) break;
  }
}
TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}
std::string TempDir::path(const std::string& name) const { return (dir_ / name).string(); }
std::string TempDir::write(const std::string& name, const std::string& content) const {
  const std::string p = path(name);
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

std::string shared_data(const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(PLUMB_SHARED_DATA) / rel;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliResult run_cli(const std::string& args, double timeout_s) {
  TempDir tmp;
  const std::string out = tmp.path("stdout"), err = tmp.path("stderr");
  const std::string limit =
      timeout_s > 0 ? "timeout -k 5 " + std::to_string(timeout_s) + " " : std::string();
  const std::string cmd =
      limit + std::string(PLUMB_CLI) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace plumb::test
