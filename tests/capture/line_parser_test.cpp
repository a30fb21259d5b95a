// The live stream's line splitter and parser: layouts as the log reader decides them, bad
// lines counted and never fatal.

#include "plumb/capture/line_parser.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace plumb::capture {
namespace {

std::vector<std::string> split_all(LineSplitter& s, const std::vector<std::string>& chunks) {
  std::vector<std::string> lines;
  for (const auto& c : chunks) s.feed(c, lines);
  return lines;
}

TEST(LineParserSplitter, JoinsLinesAcrossChunksAndDropsCrAndBom) {
  LineSplitter s;
  const auto lines = split_all(s, {"\xEF\xBB\xBFt,a", "x\r\n0.0", "1,2\n\n3", ",4"});
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "t,ax");
  EXPECT_EQ(lines[1], "0.01,2");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(s.finish(), std::optional<std::string>("3,4"));
  EXPECT_EQ(s.finish(), std::nullopt);
  EXPECT_EQ(s.bytes(), 20u);
}

TEST(LineParserSplitter, CutsRunawayLines) {
  LineSplitter s(8);
  std::vector<std::string> lines;
  s.feed(std::string(20, 'x'), lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), 8u);
}

std::string row(double t, double az, double gz = 0) {
  return std::to_string(t) + ",0.01,-0.02," + std::to_string(az) + ",0.1,0.2," + std::to_string(gz);
}

TEST(LineParser, HoldsLinesUntilTheLayoutIsDecidedThenReleasesThemInOrder) {
  LineParserOptions o;
  o.layout_lines = 8;
  LineParser p(o);
  std::vector<LiveSample> out;
  // A half line at connect, a banner, then the header and data.
  p.add_line(".02,0.1,0.98", out);
  p.add_line("MPU6050 ready", out);
  p.add_line("t,ax,ay,az,gx,gy,gz", out);
  for (int i = 0; i < 4; ++i) p.add_line(row(0.01 * i, 1.0), out);
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(p.layout());
  p.add_line(row(0.04, 1.0), out);
  ASSERT_TRUE(p.layout());
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out[0].line, 4u);
  EXPECT_DOUBLE_EQ(out[0].t_s, 0.0);
  EXPECT_DOUBLE_EQ(out[4].t_s, 0.04);
  EXPECT_DOUBLE_EQ(out[2].accel_raw.z(), 1.0);
  EXPECT_DOUBLE_EQ(out[2].gyro_raw.y(), 0.2);
  EXPECT_TRUE(std::isnan(out[2].temp_c));
  EXPECT_EQ(p.layout()->roles.size(), 7u);
  EXPECT_EQ(p.header_lines(), 3u);  // the half line and the banner are preamble
  EXPECT_EQ(p.bad_lines(), 0u);
  out.clear();
  p.add_line(row(0.05, 0.99), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].line, 9u);
}

TEST(LineParser, CountsBadLinesAndGoesOn) {
  LineParserOptions o;
  o.layout_lines = 4;
  LineParser p(o);
  std::vector<LiveSample> out;
  p.add_line("t,ax,ay,az", out);
  for (int i = 0; i < 4; ++i) p.add_line(std::to_string(0.01 * i) + ",0,0,1", out);
  ASSERT_EQ(out.size(), 4u);
  p.add_line("0.04,0,0", out);                        // short
  p.add_line("0.05,0,0,1.2.3", out);                  // not a number
  p.add_line(std::string("0.06,\x01\x02,0,1"), out);  // noise on the wire
  p.add_line("0.03,0,0,1", out);                      // time went back: a reset
  p.add_line("# a comment", out);                     // not bad
  p.add_line("", out);                                // not bad
  p.add_line("0.07,0,0,1", out);
  EXPECT_EQ(out.size(), 5u);
  EXPECT_EQ(p.bad_lines(), 4u);
  EXPECT_EQ(p.time_reversals(), 1u);
  EXPECT_EQ(p.first_bad_message(), "line 6: expected 4 fields, found 3");
  EXPECT_EQ(p.lines(), 12u);
}

TEST(LineParser, HeaderlessWhitespaceWithMillisecondsAndNoise) {
  LineParserOptions o;
  o.layout_lines = 6;
  LineParser p(o);
  std::vector<LiveSample> out;
  p.add_line(std::string("\xff\xfe\x01garbage"), out);  // binary noise at connect
  for (int i = 0; i < 6; ++i) p.add_line(std::to_string(1000 + 10 * i) + " 0 0 16384 1 2 3", out);
  ASSERT_TRUE(p.layout());
  ASSERT_EQ(out.size(), 6u);
  EXPECT_EQ(p.bad_lines(), 1u);
  EXPECT_NEAR(out[1].t_s - out[0].t_s, 0.01, 1e-12);  // milliseconds from the step
  EXPECT_DOUBLE_EQ(out[0].accel_raw.z(), 16384);
  EXPECT_DOUBLE_EQ(out[0].gyro_raw.z(), 3);
}

TEST(LineParser, NoTimeColumnUsesTheRate) {
  LineParserOptions o;
  o.layout_lines = 4;
  o.read.rate_hz = 50;
  LineParser p(o);
  std::vector<LiveSample> out;
  for (int i = 0; i < 5; ++i) p.add_line("0.0 0.0 1.0", out);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_DOUBLE_EQ(out[4].t_s, 4.0 / 50);
}

TEST(LineParser, FinishDecidesWithFewLinesAndNotALogIsAnError) {
  {
    LineParser p;
    std::vector<LiveSample> out;
    p.add_line("t,ax,ay,az", out);
    p.add_line("0,0,0,1", out);
    p.add_line("0.01,0,0,1", out);
    EXPECT_TRUE(out.empty());
    p.finish(out);
    EXPECT_EQ(out.size(), 2u);
  }
  {
    LineParserOptions o;
    o.layout_lines = 4;
    o.max_layout_lines = 8;
    LineParser p(o);
    std::vector<LiveSample> out;
    for (int i = 0; i < 10; ++i) p.add_line("hello there", out);
    EXPECT_FALSE(p.layout());
    EXPECT_FALSE(p.layout_error().empty());
    EXPECT_TRUE(out.empty());
  }
}

}  // namespace
}  // namespace plumb::capture
