// The recorder against files: what it saves, the state a front end reads, and the counts in
// its refusals, each checked against the lines the saved file really holds.

#include "plumb/capture/recorder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "plumb/core/error.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb::capture {
namespace {

using test::TempDir;

FdReader open_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  EXPECT_GE(fd, 0) << path;
  return FdReader(fd, true, path);
}

// Lines in a file: its line ends, and a last line without one.
std::uint64_t lines_in(const std::string& text) {
  const auto n = static_cast<std::uint64_t>(std::count(text.begin(), text.end(), '\n'));
  return n + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

// Polls until the recording ends by itself; its end, or the refusal's message.
std::string record(const std::string& in, const std::string& out, RecordEnd* end = nullptr,
                   RecorderOptions options = {}) {
  FdReader src = open_file(in);
  Recorder rec(src, out, options);
  try {
    std::optional<RecordEnd> e;
    while (!(e = rec.poll())) {
    }
    rec.finish(*e);
    if (end != nullptr) *end = *e;
    EXPECT_EQ(rec.state().lines_saved, lines_in(test::slurp(out)));
    return "";
  } catch (const InputError& e) {
    EXPECT_EQ(rec.lines_saved(), lines_in(test::slurp(out)));
    return e.what();
  }
}

std::string samples(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += fmt::format("{:.3f},0.01,-0.02,1.0,0.1,0.2,-0.1\n", 0.01 * i);
  return s;
}

// A run of bytes without a line end: the refusal names the lines saved before it, which are
// all the file holds, whether none, a header only, or thousands (the parser's count of lines
// would take the 4096-byte pieces of the long run for lines too).
TEST(Recorder, ALineWithoutEndIsRefusedWithTheCountOfLinesSaved) {
  TempDir d;
  const std::string junk(300000, '1');
  const std::string header = "t,ax,ay,az,gx,gy,gz\n";
  struct Case {
    std::string before;
    const char* phrase;
  };
  const Case cases[] = {
      {"", "(the 0 lines before are saved in "},
      {header, "(the 1 line before is saved in "},
      {header + samples(39), "(the 40 lines before are saved in "},
      {header + samples(2999), "(the 3000 lines before are saved in "},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.phrase);
    const std::string out = d.path("s.csv");
    const std::string why = record(d.write("in.csv", c.before + junk), out);
    EXPECT_NE(why.find("without a line end"), std::string::npos) << why;
    EXPECT_NE(why.find(c.phrase), std::string::npos) << why;
    EXPECT_EQ(test::slurp(out), c.before);
  }
}

// A whole protocol read to the end of the file: everything saved, byte for byte, and the state
// counts what the file holds.
TEST(Recorder, SavesTheStreamAsReceivedAndCountsItsLines) {
  TempDir d;
  sim::ProtocolOptions o;
  o.seed = 5;
  o.poses = 12;
  const auto rec = sim::simulate_protocol(o);
  const std::string in = d.path("in.csv");
  sim::write_log_csv(rec.log, in);
  const std::string text = test::slurp(in) + "0.5,1,2";  // a last line cut by the end
  d.write("in.csv", text);
  const std::string out = d.path("s.csv");
  RecordEnd end = RecordEnd::kComplete;
  EXPECT_EQ(record(in, out, &end), "");
  EXPECT_EQ(end, RecordEnd::kClosed);
  EXPECT_EQ(test::slurp(out), text);

  FdReader src = open_file(in);
  RecorderOptions ro;
  ro.session.min_poses = 9;
  ro.session.min_coverage = 0.2;
  ro.session.min_rotation_deg = 0;
  ro.stop_when_complete = true;
  Recorder r(src, d.path("t.csv"), ro);
  std::optional<RecordEnd> e;
  while (!(e = r.poll())) {
  }
  EXPECT_EQ(*e, RecordEnd::kComplete);
  r.finish(*e);
  const RecorderState st = r.state();
  EXPECT_TRUE(st.completion.complete);
  EXPECT_GE(st.poses, 9u);
  EXPECT_EQ(st.poses, r.session().poses().size());
  EXPECT_EQ(st.lines_saved, lines_in(test::slurp(d.path("t.csv"))));
  EXPECT_LT(st.lines_saved, lines_in(text));  // stopped when complete, before the end
  EXPECT_TRUE(st.layout_known);
  EXPECT_TRUE(st.still_start_done);
  EXPECT_GE(st.cells_covered, st.cells_needed);
  EXPECT_NE(st.fit, LiveFitStatus::kNotRun);
}

TEST(Recorder, RefusesOptionsOutOfRangeAndAnOutputItCannotCreate) {
  TempDir d;
  const std::string in = d.write("in.csv", samples(3));
  FdReader src = open_file(in);
  RecorderOptions o;
  o.timeout_s = -1;
  EXPECT_THROW((Recorder{src, d.path("s.csv"), o}), InputError);
  EXPECT_THROW((Recorder{src, d.path("no/such/dir/s.csv"), {}}), InputError);
}

}  // namespace
}  // namespace plumb::capture
