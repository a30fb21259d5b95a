#include "plumb/io/log_reader.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

using test::TempDir;

std::string error_of(const std::string& path, ReadOptions o = {}) {
  try {
    (void)read_log(path, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

Remedy remedy_of(const std::string& path, ReadOptions o = {}) {
  try {
    (void)read_log(path, o);
  } catch (const InputError& e) {
    return e.remedy();
  }
  return Remedy::kNone;
}

TEST(GuessRole, CommonHeaderNames) {
  EXPECT_EQ(guess_role("t").role, Role::kTime);
  EXPECT_EQ(guess_role("timestamp").role, Role::kTime);
  EXPECT_EQ(guess_role("t_s").role, Role::kTime);
  EXPECT_EQ(guess_role("t_s").unit, "s");
  EXPECT_EQ(guess_role("time_ms").unit, "ms");
  EXPECT_EQ(guess_role("timestamp_us").unit, "us");
  EXPECT_EQ(guess_role("ax").role, Role::kAx);
  EXPECT_EQ(guess_role("acc_x").role, Role::kAx);
  EXPECT_EQ(guess_role("accel_y").role, Role::kAy);
  EXPECT_EQ(guess_role("AccZ").role, Role::kAz);
  EXPECT_EQ(guess_role("ax_g").role, Role::kAx);
  EXPECT_EQ(guess_role("ax_g").unit, "g");
  EXPECT_EQ(guess_role("acc_x [m/s^2]").unit, "ms2");
  EXPECT_EQ(guess_role("gx").role, Role::kGx);
  EXPECT_EQ(guess_role("gyr_y").role, Role::kGy);
  EXPECT_EQ(guess_role("gyro_z").role, Role::kGz);
  EXPECT_EQ(guess_role("mag_x").role, Role::kMx);
  EXPECT_EQ(guess_role("mz").role, Role::kMz);
  EXPECT_EQ(guess_role("temp").role, Role::kTemp);
  EXPECT_EQ(guess_role("temperature").role, Role::kTemp);
  EXPECT_EQ(guess_role("temp_C").role, Role::kTemp);
  EXPECT_EQ(guess_role("n_samples").role, Role::kNone);
  EXPECT_EQ(guess_role("part").role, Role::kNone);
}

TEST(ReadLog, CsvWithHeader) {
  TempDir d;
  const auto p = d.write(
      "a.csv", "t,ax,ay,az,gx,gy,gz\n0,0,0,1,0,0,0\n0.01,0,0,1,0,0,0.5\n0.02,0,0,1,0,0,0\n");
  const ImuLog log = read_log(p);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_TRUE(log.has_accel());
  EXPECT_TRUE(log.has_gyro());
  EXPECT_DOUBLE_EQ(log.gyro_raw[1].z(), 0.5);
  EXPECT_NEAR(log.rate_hz, 100.0, 1e-9);
}

TEST(ReadLog, PreambleHeaderAndNoTimestampsTakesTheRateFromThePreamble) {
  TempDir d;
  const auto p =
      d.write("m.csv",
              "Fs,100\nLogging Type,0\nInitialization time,36.5\nWaiting time,3\n"
              "ax,ay,az,gx,gy,gz\n-12,-812,15032,-447,156,-86\n-208,-828,14796,-398,132,-63\n"
              "-252,-828,14884,-478,124,-91\n");
  const ImuLog log = read_log(p);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_TRUE(log.timestamps_synthesised);
  EXPECT_NEAR(log.t_s[2], 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(log.accel_raw[0].z(), 15032);
}

TEST(ReadLog, WhitespaceHeaderlessFourColumnsIsTimeAndAccel) {
  TempDir d;
  const auto p = d.write("x.mat",
                         "   2.9840000e-02   3.3108000e+04   3.3329000e+04   3.6429000e+04\n"
                         "   3.9857000e-02   3.3096000e+04   3.3336000e+04   3.6437000e+04\n"
                         "   4.9840000e-02   3.3104000e+04   3.3333000e+04   3.6429000e+04\n");
  const ImuLog log = read_log(p);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_DOUBLE_EQ(log.t_s[0], 0.02984);
  EXPECT_DOUBLE_EQ(log.accel_raw[1].y(), 33336);
}

TEST(ReadLog, CrlfBomAndSemicolons) {
  TempDir d;
  const auto p =
      d.write("b.csv", "\xEF\xBB\xBFtime;ax;ay;az\r\n0;1;2;3\r\n0.01;1;2;3\r\n0.02;1;2;3\r\n");
  const ImuLog log = read_log(p);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_DOUBLE_EQ(log.accel_raw[2].z(), 3);
}

TEST(ReadLog, TimeUnitsFromTheStepAndFromTheName) {
  TempDir d;
  const auto ms = d.write("ms.csv", "t,ax,ay,az\n1000,0,0,1\n1010,0,0,1\n1020,0,0,1\n");
  EXPECT_NEAR(read_log(ms).rate_hz, 100.0, 1e-9);
  const auto ns =
      d.write("ns.csv", "t,ax,ay,az\n1000000000,0,0,1\n1005000000,0,0,1\n1010000000,0,0,1\n");
  EXPECT_NEAR(read_log(ns).rate_hz, 200.0, 1e-6);
  const auto named = d.write("us.csv", "timestamp_us,ax,ay,az\n0,0,0,1\n5000,0,0,1\n10000,0,0,1\n");
  EXPECT_NEAR(read_log(named).rate_hz, 200.0, 1e-9);
}

TEST(ReadLog, TextLabelColumnsAreKeptOutOfTheNumbers) {
  TempDir d;
  const auto p = d.write("l.csv",
                         "part,samples,acc_x,acc_y,acc_z\nx_a,1,-2052.0,-28.0,-73.0\n"
                         "x_a,2,-2059.0,-29.0,-77.0\nx_a,3,-2051,-29,-75\n");
  ReadOptions o;
  o.rate_hz = 204.8;
  const ImuLog log = read_log(p, o);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_DOUBLE_EQ(log.accel_raw[0].x(), -2052);
}

TEST(ReadLog, ExplicitColumns) {
  TempDir d;
  const auto p = d.write("c.txt", "1 0.0 9 9 0 0 1\n2 0.01 9 9 0 0 1\n3 0.02 9 9 0 0 1\n");
  ReadOptions o;
  o.columns = {Role::kNone, Role::kTime, Role::kNone, Role::kNone, Role::kAx, Role::kAy, Role::kAz};
  const ImuLog log = read_log(p, o);
  EXPECT_DOUBLE_EQ(log.accel_raw[0].z(), 1);
  EXPECT_NEAR(log.t_s[2], 0.02, 1e-15);
}

TEST(ReadLogErrors, NotANumberNamesFileLineAndColumn) {
  TempDir d;
  const auto p =
      d.write("log.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.03,0,0,1.2.3\n");
  EXPECT_EQ(error_of(p), p + ":5: column 'az': not a number: \"1.2.3\"");
}

TEST(ReadLogErrors, NanAndInf) {
  TempDir d;
  const auto p = d.write("n.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.03,nan,0,1\n");
  EXPECT_EQ(error_of(p), p + ":5: column 'ax': not a finite number: \"nan\"");
  const auto q = d.write("i.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.03,0,inf,1\n");
  EXPECT_EQ(error_of(q), q + ":5: column 'ay': not a finite number: \"inf\"");
  const auto r =
      d.write("big.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.03,0,1e999,1\n");
  EXPECT_EQ(error_of(r), r + ":5: column 'ay': beyond double range: \"1e999\"");
}

TEST(ReadLogErrors, TooFewColumns) {
  TempDir d;
  const auto p = d.write("f.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.03,0,0\n");
  EXPECT_EQ(error_of(p), p + ":5: expected 4 fields, found 3");
}

TEST(ReadLogErrors, EmptyFileAndHeaderOnly) {
  TempDir d;
  const auto e = d.write("e.csv", "");
  EXPECT_EQ(error_of(e), e + ": empty file: no data rows");
  const auto h = d.write("h.csv", "t,ax,ay,az\n");
  EXPECT_EQ(error_of(h), h + ":1: header only: no data rows");
}

TEST(ReadLogErrors, TimestampsMustIncrease) {
  TempDir d;
  const auto p = d.write("t.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.015,0,0,1\n");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":5: column 't': timestamp 0.015 is before the previous row's"),
            std::string::npos)
      << e;
  const auto q = d.write("dup.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.02,0,0,1\n");
  EXPECT_NE(error_of(q).find("is the same as the previous row's"), std::string::npos);
}

TEST(ReadLogErrors, SkipBadRowsCountsThem) {
  TempDir d;
  const auto p = d.write(
      "s.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,x,1\n0.03,0,0,1\n0.04,0,0\n0.05,0,0,1\n");
  ReadOptions o;
  o.skip_bad_rows = true;
  const ImuLog log = read_log(p, o);
  EXPECT_EQ(log.size(), 4u);
  bool warned = false;
  for (const auto& s : log.decisions)
    warned |= s.find("skipped 2 malformed rows") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(ReadLogErrors, HeaderlessOddColumnCountAsksForColumns) {
  TempDir d;
  const auto p = d.write("o.csv", "1,2,3,4,5\n1,2,3,4,5\n1,2,3,4,5\n");
  // The library says what the data lacks; the tool names the flag (`pass --columns`).
  EXPECT_NE(error_of(p).find("cannot tell which is which"), std::string::npos) << error_of(p);
  EXPECT_EQ(remedy_of(p), Remedy::kNameColumns);
  const auto r = test::run_cli("inspect " + p);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("pass --columns"), std::string::npos) << r.err;
}

TEST(ReadLogErrors, NoTimeAndNoRate) {
  TempDir d;
  const auto p = d.write("r.csv", "ax,ay,az\n0,0,1\n0,0,1\n0,0,1\n");
  EXPECT_NE(error_of(p).find("no time column and no rate"), std::string::npos);
  EXPECT_EQ(error_of(p).find("--"), std::string::npos) << "a library message names no flag";
  EXPECT_EQ(remedy_of(p), Remedy::kNameTimeColumn);
  const auto r = test::run_cli("inspect " + p);
  EXPECT_NE(r.err.find("no time column and no rate; pass --rate HZ"), std::string::npos) << r.err;
}

TEST(ReadLogErrors, BinaryData) {
  TempDir d;
  const auto p = d.write("bin.csv", std::string("t,ax\x01\x02\x00\x03", 8));
  EXPECT_NE(error_of(p).find("binary data"), std::string::npos);
}

TEST(ReadLogErrors, SkipBadRowsAlsoSkipsGarbageAtConnect) {
  TempDir d;
  const auto p = d.write("g.csv", std::string("\x01\x02\xff junk\n", 9) +
                                      "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n\x03\x04\n0.02,0,0,1\n");
  EXPECT_NE(error_of(p).find("binary data"), std::string::npos);
  ReadOptions o;
  o.skip_bad_rows = true;
  const ImuLog log = read_log(p, o);
  EXPECT_EQ(log.size(), 3u);
}

TEST(ReadLogErrors, MissingFile) {
  EXPECT_NE(error_of("/nonexistent/log.csv").find("/nonexistent/log.csv: cannot open"),
            std::string::npos);
}

TEST(SplitLogs, AccelAndGyroFilesMustShareTimestamps) {
  TempDir d;
  const auto a = d.write("a.mat", "0.00 1 2 3\n0.01 1 2 3\n0.02 1 2 3\n");
  const auto g = d.write("g.mat", "0.00 4 5 6\n0.01 4 5 6\n0.02 4 5 6\n");
  const ImuLog log = read_split_logs({a, g, ""});
  EXPECT_DOUBLE_EQ(log.accel_raw[0].x(), 1);
  EXPECT_DOUBLE_EQ(log.gyro_raw[0].x(), 4);
  const auto bad = d.write("g2.mat", "0.00 4 5 6\n0.01 4 5 6\n0.03 4 5 6\n");
  EXPECT_THROW((void)read_split_logs({a, bad, ""}), InputError);
}

TEST(LogReader, StreamsRowsPastTheSampledLines) {
  TempDir d;
  std::string text = "t,ax,ay,az\n";
  for (int i = 0; i < 5000; ++i)
    text += std::to_string(i * 0.01) + ",0,0," + std::to_string(i) + "\n";
  const auto p = d.write("long.csv", text);
  LogReader r(p, {});
  Row row;
  int n = 0;
  while (r.next(row)) {
    ASSERT_DOUBLE_EQ(row.value[static_cast<int>(Role::kAz)], n);
    ++n;
  }
  EXPECT_EQ(n, 5000);
}

// A reader told its columns after it has seen the layout (a per-sensor file) decides the
// layout as one opened with them: the same roles, time units, decisions and rows, the sampled
// rows included.
TEST(LogReader, ColumnsGivenLateReadAsColumnsGivenAtOpen) {
  TempDir d;
  std::string text = "# gyro\n";
  for (int i = 0; i < 600; ++i)
    text += fmt::format("{} {} {} {}\n", 1000 + 10 * i, 0.5 * i, -0.25 * i, i % 7);  // ms
  const auto p = d.write("gyro.txt", text);
  const std::vector<Role> roles = {Role::kTime, Role::kGx, Role::kGy, Role::kGz};
  ReadOptions given;
  given.columns = roles;
  given.columns_decision = "per-sensor file: columns read as t,gx,gy,gz";
  LogReader at_open(p, given), late(p, {});
  EXPECT_EQ(late.layout().roles[1], Role::kAx);  // a headerless 4-column file, read alone
  late.use_columns(roles, given.columns_decision);
  EXPECT_EQ(late.layout().roles, at_open.layout().roles);
  EXPECT_EQ(late.layout().time_units, at_open.layout().time_units);
  EXPECT_EQ(late.layout().decisions, at_open.layout().decisions);
  EXPECT_TRUE(late.layout().columns_given);
  Row a, b;
  int rows = 0;
  while (at_open.next(a)) {
    ASSERT_TRUE(late.next(b));
    ASSERT_EQ(a.line, b.line);
    for (Role r : roles) ASSERT_EQ(a.value[static_cast<int>(r)], b.value[static_cast<int>(r)]);
    ++rows;
  }
  EXPECT_FALSE(late.next(b));
  EXPECT_EQ(rows, 600);
}

TEST(LogReader, ARefusedFileLeavesNoDescriptorOpen) {
  TempDir dir;
  const std::string empty = dir.write("empty.csv", "");
  auto open_fds = [] {
    return std::distance(std::filesystem::directory_iterator("/proc/self/fd"),
                         std::filesystem::directory_iterator());
  };
  const auto before = open_fds();
  for (int i = 0; i < 100; ++i) EXPECT_THROW(LogReader(empty, {}), InputError);
  EXPECT_EQ(open_fds(), before);
}

// 400 rows cycling through four templates, "{}" the row's time; the file's text after
// `header`, and the lines.
struct CycledRows {
  std::string text;
  std::vector<std::string> lines;
};
CycledRows cycled_rows(const char* const (&rows)[4], const std::string& header) {
  CycledRows c{header, {}};
  for (int i = 0; i < 400; ++i) {
    std::string line = rows[i % 4];
    line.replace(line.find("{}"), 2, std::to_string(i * 0.01));
    c.lines.push_back(line);
    c.text += line + "\n";
  }
  return c;
}

// Reads every row of `r` and expects each of `lines` in turn: its fields as split_fields splits
// the line, its first `numeric` values as strtod reads those fields; then no more rows.
void expect_read_as_split(LogReader& r, const std::vector<std::string>& lines, char delimiter,
                          int numeric) {
  Row row;
  for (const auto& line : lines) {
    ASSERT_TRUE(r.next(row));
    std::vector<std::string_view> want;
    split_fields(line, delimiter, want);
    ASSERT_EQ(row.fields.size(), want.size()) << line;
    for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(row.fields[k], want[k]) << line;
    for (int k = 0; k < numeric; ++k) {
      const std::string f(want[static_cast<std::size_t>(k)]);
      EXPECT_EQ(row.value[k], std::strtod(f.c_str(), nullptr)) << line;
    }
  }
  EXPECT_FALSE(r.next(row));
}

// Rows the one-pass reader takes (plain numbers) and rows it hands to the general path
// (blanks, signs, exponents, empty text) read the same: values as strtod reads the trimmed
// field, fields trimmed; and a bad row far past the sample is still named by line and column.
TEST(LogReader, PlainAndUntidyRowsReadAlike) {
  const char* const kRows[] = {"{},1.5,-2.25,9.81,a", "{}, +1.5 ,2e-3,\t9.8 ,b c",
                               "{},+7,-0.0,1E+2,x", "{},1.5,2,3,"};
  TempDir d;
  const auto [text, lines] = cycled_rows(kRows, "t,ax,ay,az,label\n");
  LogReader r(d.write("mixed.csv", text), {});
  expect_read_as_split(r, lines, ',', 4);

  const std::string head = text.substr(0, text.find("0.5"));  // the header and 50 rows
  EXPECT_NE(error_of(d.write("extra.csv", head + "0.5,1,2,3,a,b\n"))
                .find("extra.csv:52: expected 5 fields, found 6"),
            std::string::npos);
  EXPECT_NE(error_of(d.write("junk.csv", head + "0.5,1,2.5x,3,a\n"))
                .find("junk.csv:52: column 'ay': not a number: \"2.5x\""),
            std::string::npos);
  EXPECT_NE(error_of(d.write("cut.csv", head + "0.5,1,2\n")).find("cut.csv:52: expected 5"),
            std::string::npos);
}

// The blank-separated logs (imu_tk's .mat files, many loggers' dumps): rows of numbers only,
// tidy or padded with spaces, tabs and a '\r', read one pass as the general path reads them;
// the errors still name the line and the column.
TEST(LogReader, PlainBlankSeparatedRowsReadAsTheGeneralPath) {
  const char* const kRows[] = {"{} 1.5 -2.25 9.81", "   {}\t +1.5   2e-3 \t9.8  ",
                               "{} +7 -0.0 1E+2\r", "{} 3.3108000e+04 3.3329000e+04 3.6429000e+04"};
  TempDir d;
  const auto [text, lines] = cycled_rows(kRows, "t ax ay az\n");
  LogReader r(d.write("blanks.txt", text), {});
  ASSERT_EQ(r.layout().delimiter, ' ');
  expect_read_as_split(r, lines, ' ', 4);

  const std::string head = text.substr(0, text.find("0.5"));  // the header and 50 rows
  EXPECT_NE(error_of(d.write("extra.txt", head + "0.5 1 2 3 4\n"))
                .find("extra.txt:52: expected 4 fields, found 5"),
            std::string::npos);
  EXPECT_NE(error_of(d.write("junk.txt", head + "0.5 1 2.5x 3\n"))
                .find("junk.txt:52: column 'ay': not a number: \"2.5x\""),
            std::string::npos);
}

}  // namespace
}  // namespace plumb::io
