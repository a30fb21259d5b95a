// Hostile and degenerate inputs, end to end: each case runs `plumb calibrate LOG -o out.yaml`
// and expects its exit code (2 bad input, 3 data that cannot support the fit), one line on
// stderr naming the file and saying what is wrong, no output file, and an answer within a
// time bound. Small cases are files in tests/data/bad; large or synthetic ones are made here
// (from `plumb simulate` or a few lines of generator), never committed. A BOM and CRLF line
// ends are not errors: those cases must calibrate exactly as the plain log does.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

constexpr double kTimeBoundS = 60;  // per case; a hang is killed at twice this

std::string committed(const std::string& name) {
  return std::string(PLUMB_SOURCE_DIR) + "/tests/data/bad/" + name;
}

// `plumb simulate` into `dir`, returning the recording's path.
std::string simulate(const TempDir& dir, const std::string& name, const std::string& args = "") {
  const std::string path = dir.path(name);
  const auto r = run_cli("simulate -q -o " + path + " --seed 5 " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

// Every data line of a CSV (after the header) through `edit`, written to `name`.
std::string rewrite(const TempDir& dir, const std::string& from, const std::string& name,
                    const std::function<std::string(std::size_t, const std::string&)>& edit) {
  std::istringstream in(test::slurp(from));
  std::ostringstream out;
  std::string line;
  std::getline(in, line);
  out << line << '\n';
  for (std::size_t i = 0; std::getline(in, line); ++i) out << edit(i, line) << '\n';
  return dir.write(name, out.str());
}

std::string fmt_time(double t_s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9f", t_s);
  return b;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  return f;
}

std::string join(const std::vector<std::string>& f) {
  std::string s;
  for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
  return s;
}

// t,ax,ay,az at 100 Hz in g, white noise of 2 mg, gravity along `g_of(t)`.
std::string accel_log(const TempDir& dir, const std::string& name, std::size_t samples,
                      const std::function<Eigen::Vector3d(double)>& g_of) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::string csv = "t,ax,ay,az\n";
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / 100.0;
    const Eigen::Vector3d g = g_of(t);
    char line[96];
    std::snprintf(line, sizeof line, "%.2f,%.6f,%.6f,%.6f\n", t, g[0] + noise(rng),
                  g[1] + noise(rng), g[2] + noise(rng));
    csv += line;
  }
  return dir.write(name, csv);
}

struct BadCase {
  std::string name;
  std::function<std::string(const TempDir&)> input;  // makes (or names) the log
  int exit_code;
  std::string message;  // expected within the one line on stderr
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

std::vector<BadCase> cases() {
  auto file = [](const char* name) { return [name](const TempDir&) { return committed(name); }; };
  return {
      {"empty", file("empty.csv"), 2, ": empty file: no data rows"},
      {"header_only", file("header_only.csv"), 2, ":1: header only: no data rows"},
      {"binary", file("binary.bin"), 2, ":1: binary data where a text line was expected"},
      {"mixed_delimiters", file("mixed_delimiters.csv"), 2,
       ":4: expected 4 fields, found 1 (this row is separated by ';', the log by ',')"},
      {"missing_columns", file("missing_columns.csv"), 2, ":4: expected 7 fields, found 5"},
      {"nan", file("nan.csv"), 2, ":4: column 'ay': not a finite number: \"NaN\""},
      {"inf", file("inf.csv"), 2, ":4: column 'az': not a finite number: \"-inf\""},
      {"beyond_float_range", file("beyond_float.csv"), 2,
       ":4: column 'ay': beyond float range: \"3.5e38\""},
      {"beyond_double_range", file("beyond_double.csv"), 2,
       ":4: column 'ay': beyond double range: \"1e400\""},
      {"timestamps_backwards", file("time_backwards.csv"), 2,
       ":5: column 't': timestamp 0.015 is before the previous row's"},
      {"timestamps_duplicated", file("time_duplicated.csv"), 2,
       ":5: column 't': timestamp 0.02 is the same as the previous row's"},
      {"timestamps_hour_gap",
       [](const TempDir& d) {
         return rewrite(d, simulate(d, "sim.csv"), "gap.csv", [](std::size_t i, std::string l) {
           if (i < 3000) return l;
           auto f = split(l);
           f[0] = fmt_time(std::stod(f[0]) + 3600.0);
           return join(f);
         });
       },
       3, ": the timestamps jump by 3600.0 s after t = 29.99 s"},
      {"line_of_2_GB",
       // A sparse file: 2 GiB of NUL bytes after the header, without writing them.
       [](const TempDir& d) {
         const std::string p = d.write("huge.csv", "t,ax,ay,az\n");
         std::filesystem::resize_file(p, std::uintmax_t{2} << 30);
         return p;
       },
       2, ":2: line longer than 1048576 bytes: not a text log?"},
      {"line_of_3_MB_text",
       [](const TempDir& d) {
         std::string l;
         while (l.size() < (3u << 20)) l += "1.25,";
         return d.write("long.csv", l + "1\n");
       },
       2, ":1: line longer than 1048576 bytes: not a text log?"},
      {"never_stops_moving",
       [](const TempDir& d) {
         return accel_log(d, "moving.csv", 6000, [](double t) {
           return Eigen::Vector3d(std::sin(0.7 * t) * std::cos(0.3 * t),
                                  std::sin(0.7 * t) * std::sin(0.3 * t), std::cos(0.7 * t));
         });
       },
       3, "no still interval: the log's 1 quietest stretches are all moving"},
      {"every_pose_in_one_plane",
       // A still start, then 24 poses 15 deg apart, turning about x only.
       [](const TempDir& d) {
         return accel_log(d, "plane.csv", 2000 + 24 * 400, [](double t) {
           const double k = std::clamp((t - 20.0) / 4.0, 0.0, 24.0);
           const double step = std::floor(k), frac = std::min(1.0, (k - step) * 4.0);
           const double a = (step + frac) * 15.0 * M_PI / 180.0;
           return Eigen::Vector3d(0.0, std::sin(a), std::cos(a));
         });
       },
       3, "do not pin the accelerometer model down"},
      {"saturated_samples",
       // x and y clipped at 9000 counts (0.55 g): every pose with x or y near vertical.
       [](const TempDir& d) {
         return rewrite(d, simulate(d, "sim.csv"), "sat.csv", [](std::size_t, std::string l) {
           auto f = split(l);
           for (int k : {1, 2}) f[k] = std::to_string(std::clamp(std::stoi(f[k]), -9000, 9000));
           return join(f);
         });
       },
       3, "saturated poses left out (first: pose at "},
      {"magnetometer_turned_about_one_axis",
       // Readings on a circle: the sensor turned about its z axis only.
       [](const TempDir& d) {
         std::string csv = "Fs,50\nmx,my,mz\n";
         for (int i = 0; i < 500; ++i) {
           const double a = 0.02 * i;
           csv += std::to_string(std::lround(6000 + 700 * std::cos(a))) + "," +
                  std::to_string(std::lround(200 + 1100 * std::sin(a))) + ",3400\n";
         }
         return d.write("circle.csv", csv);
       },
       3, "one axis only"},
  };
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, RefusedWithItsExitCodeAndOneLineAndNoOutput) {
  const BadCase& c = GetParam();
  TempDir dir;
  const std::string log = c.input(dir), out = dir.path("out.yaml");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_cli("calibrate -q " + log + " -o " + out, 2 * kTimeBoundS);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
  EXPECT_EQ(r.err.find("plumb: " + log), 0u) << "names the file: " << r.err;
  EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << "no numbers printed: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_LT(took, kTimeBoundS);
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  EXPECT_LT(usage.ru_maxrss, 512L << 10) << "peak memory [KiB] of the tool";  // no 2 GB line
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name; });

// A byte-order mark and CRLF line ends are read fine: the same calibration as the plain log.
class ReadAlike : public ::testing::TestWithParam<std::string> {};

TEST_P(ReadAlike, CalibratesExactlyAsThePlainLog) {
  TempDir dir;
  const std::string plain = simulate(dir, "plain.csv");
  std::string text = test::slurp(plain);
  if (GetParam() == "bom") {
    text = "\xEF\xBB\xBF" + text;
  } else {
    std::string crlf;
    for (char ch : text) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
    text = crlf;
  }
  const std::string variant = dir.write(GetParam() + ".csv", text);
  ASSERT_NE(test::slurp(variant), test::slurp(plain));
  const auto a =
      run_cli("calibrate -q " + plain + " -o " + dir.path("plain.yaml"), 2 * kTimeBoundS);
  const auto b =
      run_cli("calibrate -q " + variant + " -o " + dir.path("variant.yaml"), 2 * kTimeBoundS);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(test::slurp(dir.path("variant.yaml")), test::slurp(dir.path("plain.yaml")));
}

INSTANTIATE_TEST_SUITE_P(Corpus, ReadAlike, ::testing::Values("bom", "crlf"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace plumb
