// The calibration store from the command line: calibrate --store adds each session once even
// with two writers at once, history prints the sessions and their statistics, apply and
// export take the session that applies, and a store that cannot be read or written is one
// line, exit 2, and left as it was.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "plumb/history/store.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

class HistoryCli : public ::testing::Test {
 protected:
  // A short simulated protocol (12 poses, 65 s): calibrated in about 0.1 s.
  std::string simulated(const std::string& name, int seed, int poses = 12) const {
    const std::string path = dir.path(name);
    const auto r = run_cli(
        fmt::format("simulate -q -o {} --poses {} --still-start 10 --hold 3 --move 2 --seed {}",
                    path, poses, seed));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return path;
  }
  // Sets the file's modification time to `unix_s` (the recording's time for the store).
  static void date(const std::string& path, double unix_s) {
    using namespace std::chrono;
    const auto sys =
        system_clock::time_point(duration_cast<system_clock::duration>(duration<double>(unix_s)));
    fs::last_write_time(path, fs::file_time_type::clock::from_sys(sys));
  }
  test::TempDir dir;
  std::string db() const { return dir.path("cal.db"); }
};

// Two calibrate --store at once, 50 times: SQLite's locks (write-ahead log, busy timeout)
// keep every session, each once, and the file sound.
TEST_F(HistoryCli, TwoWritersAtOnceFiftyTimesAddEverySessionOnce) {
  const std::string log = simulated("rec.csv", 3);
  const std::string one =
      fmt::format("{} calibrate -q {} --store {} --device ", PLUMB_CLI, log, db());
  for (int round = 0; round < 50; ++round) {
    const std::string both = fmt::format(
        "sh -c '{0}a >/dev/null 2>&1 & a=$!; {0}b >/dev/null 2>&1 & b=$!; wait $a; ra=$?; "
        "wait $b; rb=$?; exit $((ra * 16 + rb))'",
        one);
    ASSERT_EQ(std::system(both.c_str()), 0) << "round " << round;
  }
  const history::Store store(db(), history::Store::Access::kRead);
  EXPECT_EQ(store.integrity_check(), "ok");
  const auto sessions = store.sessions();
  ASSERT_EQ(sessions.size(), 100u);
  std::set<std::int64_t> ids;
  for (const auto& s : sessions) ids.insert(s.id);
  EXPECT_EQ(ids.size(), 100u);
  EXPECT_EQ(store.sessions("a").size(), 50u);
  EXPECT_EQ(store.sessions("b").size(), 50u);
}

TEST_F(HistoryCli, HistoryPrintsTheSessionsTheirParametersAndStatistics) {
  for (int k = 0; k < 3; ++k) {
    const std::string log = simulated(fmt::format("rec{}.csv", k), 10 + k);
    const auto r = run_cli(fmt::format("calibrate -q {} --store {} --device imu-7", log, db()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto h = run_cli("history " + db() + " --device imu-7");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  EXPECT_NE(h.out.find("device imu-7: 3 sessions"), std::string::npos) << h.out;
  for (const char* group : {"accel.bias", "accel.scale", "accel.T", "gyro.bias", "gyro.matrix"})
    EXPECT_EQ(test::count_of(h.out, std::string("  ") + group), 2u) << group << "\n" << h.out;
  EXPECT_NE(h.out.find("repeatability"), std::string::npos);
  EXPECT_NE(h.out.find("drift"), std::string::npos);
  const auto all = run_cli("history " + db() + " --all");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_NE(all.out.find("spread over 1 device"), std::string::npos) << all.out;
  const std::string html = dir.path("history.html");
  const auto rep = run_cli("history " + db() + " --report " + html);
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const std::string page = test::slurp(html);
  EXPECT_NE(page.find("imu-7: accel.bias b_x"), std::string::npos);
  EXPECT_NE(page.find("+2 sigma"), std::string::npos);
  EXPECT_NE(page.find("days since"), std::string::npos);
}

TEST_F(HistoryCli, ApplyAndExportTakeTheSessionThatApplies) {
  const std::string monday = simulated("monday.csv", 21), tuesday = simulated("tuesday.csv", 22);
  date(monday, 1.7e9);
  date(tuesday, 1.7e9 + 86400);
  for (const auto& log : {monday, tuesday})
    ASSERT_EQ(run_cli(fmt::format("calibrate -q {} --store {} --device d", log, db())).exit_code,
              0);
  const std::string flight = simulated("flight.csv", 23);
  date(flight, 1.7e9 + 3600);  // between the two: Monday's
  const auto a = run_cli(
      fmt::format("apply --store {} --device d {} -o {}", db(), flight, dir.path("out.csv")));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("calibration: session 1 of d"), std::string::npos) << a.err;
  EXPECT_NE(a.err.find("the latest before the log's time"), std::string::npos) << a.err;
  const auto s2 = run_cli(fmt::format("apply --store {} --device d --session 2 {} -o {}", db(),
                                      flight, dir.path("out2.csv")));
  ASSERT_EQ(s2.exit_code, 0) << s2.err;
  EXPECT_NE(s2.err.find("calibration: session 2 of d"), std::string::npos) << s2.err;
  const auto e = run_cli(fmt::format("export --store {} --device d --format json", db()));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.err.find("calibration: session 2 of d"), std::string::npos) << e.err;
  date(flight, 1.7e9 - 3600);  // before either: none applies
  const auto none = run_cli(
      fmt::format("apply --store {} --device d {} -o {}", db(), flight, dir.path("out3.csv")));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("has no calibration recorded at or before"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir.path("out3.csv")));
}

TEST_F(HistoryCli, ARefusedCalibrationIsKeptOnlyWhenAsked) {
  const std::string few = simulated("few.csv", 5, 4);  // 4 poses: the accelerometer refused
  auto r = run_cli(fmt::format("calibrate -q {} --store {} --device d", few, db()));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(history::Store(db(), history::Store::Access::kRead).sessions().empty());
  r = run_cli(fmt::format("calibrate -q {} --store {} --device d --keep-refused", few, db()));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const auto sessions = history::Store(db(), history::Store::Access::kRead).sessions();
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_TRUE(sessions[0].refused);
  EXPECT_FALSE(sessions[0].reason.empty());
}

TEST_F(HistoryCli, BadStoresAreOneLineExitTwoAndLeftAsTheyWere) {
  const std::string text = dir.write("notes.db", "not a database\n");
  const std::string log = simulated("rec.csv", 7);
  struct Case {
    std::string args, expected;
  };
  const std::string empty = dir.write("empty.db", "");
  for (const Case& c : std::vector<Case>{
           {"history " + text, text + ": not a plumb calibration store"},
           {"history " + dir.path("absent.db"), "no such calibration store"},
           {"history " + empty, empty + ": an empty file"},
           {fmt::format("calibrate -q {} --store {} --device d", log, text),
            text + ": not a plumb calibration store"},
       }) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(test::count_of(r.err, "\n"), 1u) << r.err;
  }
  EXPECT_EQ(test::slurp(text), "not a database\n");
  EXPECT_EQ(test::slurp(empty), "");
  ASSERT_EQ(run_cli(fmt::format("calibrate -q {} --store {} --device d", log, db())).exit_code, 0);
  const auto unknown = run_cli("history " + db() + " --device nope");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("no device 'nope' (the store holds d)"), std::string::npos)
      << unknown.err;
  // Read-only: refused before calibrating, nothing written (the calibration file neither).
  run_cli("history " + db());  // reading leaves it as it was
  const auto before = test::slurp(db());
  fs::permissions(db(), fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const auto ro = run_cli(fmt::format("calibrate -q {} --store {} --device d -o {}", log, db(),
                                      dir.path("calib.yaml")));
  EXPECT_EQ(ro.exit_code, 2);
  EXPECT_NE(ro.err.find(db() + ": the store is read-only"), std::string::npos) << ro.err;
  EXPECT_EQ(test::slurp(db()), before);
  EXPECT_FALSE(fs::exists(dir.path("calib.yaml")));
}

}  // namespace
}  // namespace plumb
