#pragma once
// Helpers shared by the tests: temporary folders, the public recordings, running the CLI,
// and matchers that print expected, actual and difference.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace plumb::test {

/// A fresh temporary folder, removed with the object.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::string path(const std::string& name) const;
  /// Writes `content` to `name` in the folder and returns its path.
  std::string write(const std::string& name, const std::string& content) const;

 private:
  std::filesystem::path dir_;
};

/// `../shared/data/<rel>`; empty when the folder is absent.
std::string shared_data(const std::string& rel);

/// True under CI=true, where a test that cannot run fails instead of skipping.
bool in_ci();

/// Skips the test, saying why (a std::string); under CI=true fails it instead, since nothing
/// a test needs may be missing there.
#define PLUMB_SKIP_UNLESS_CI(why)                                                       \
  do {                                                                                  \
    const std::string plumb_why_ = (why);                                               \
    if (::plumb::test::in_ci()) GTEST_FAIL() << "CI=true, not skipped: " << plumb_why_; \
    GTEST_SKIP() << plumb_why_;                                                         \
  } while (false)

/// Skips the test (saying so) when a public recording is absent; fails it under CI=true.
#define PLUMB_REQUIRE_DATA(var, rel)                       \
  const std::string var = ::plumb::test::shared_data(rel); \
  if (var.empty())                                         \
  PLUMB_SKIP_UNLESS_CI(std::string("skipped: ") + (rel) + " not found in " + PLUMB_SHARED_DATA)

/// Result of running the plumb binary.
struct CliResult {
  int exit_code = -1;
  std::string out, err;
};
/// Runs `plumb <args>` (a shell-quoted argument string); with `timeout_s` > 0 it is killed
/// after that long and the exit code is 124 (timeout(1)'s).
CliResult run_cli(const std::string& args, double timeout_s = 0);

/// Reads a whole file.
std::string slurp(const std::string& path);

/// How often `what` occurs in `s` (not overlapping).
inline std::size_t count_of(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

inline ::testing::AssertionResult near_vec(const Eigen::VectorXd& expected,
                                           const Eigen::VectorXd& actual, double tol) {
  const double err = (expected - actual).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  Eigen::IOFormat f(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", ", ", "", "", "[", "]");
  return ::testing::AssertionFailure()
         << "expected " << expected.transpose().format(f) << "\n  actual "
         << actual.transpose().format(f) << "\n  max |diff| " << err << " > " << tol;
}

}  // namespace plumb::test
