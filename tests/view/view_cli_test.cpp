// `plumb record --view` and `plumb view LOG` end to end: the saved stream byte-identical with
// and without the page (no client; a client that stops reading for 10 s), the addresses
// refused, and a finished log's page against the library's replay and calibrate's file.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>
#include <thread>

#include "plumb/capture/live_snapshot.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/view/replay.hpp"
#include "support/test_support.hpp"
#include "view/view_support.hpp"

namespace plumb {
namespace {

using test::Background;
using test::http_get;
using test::run_cli;

// The calibration file without the lines that name the session's file.
std::string blocks(const std::string& path) {
  std::istringstream in(test::slurp(path));
  std::string line, kept;
  while (std::getline(in, line))
    if (line.find(".csv") == std::string::npos) kept += line + "\n";
  return kept;
}

class ViewCli : public ::testing::Test {
 protected:
  void SetUp() override {
    sim = dir.path("sim.csv");
    const auto s = run_cli("simulate -q -o " + sim + " --seed 5");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    csv = test::slurp(sim);
  }
  test::TempDir dir;
  std::string sim, csv;
};

TEST_F(ViewCli, SavedStreamIsByteIdenticalWithAndWithoutTheView) {
  const std::string plain = dir.path("plain.csv");
  const auto p = test::run_cli_from("record --stdin -q -o " + plain, sim);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  ASSERT_EQ(test::slurp(plain), csv);

  // A page that never connects.
  const std::string quiet = dir.path("quiet.csv");
  {
    Background rec(dir, {"record", "--stdin", "-q", "-o", quiet, "--view"}, sim);
    EXPECT_GT(rec.wait_for_port(), 0) << rec.err();
    ASSERT_TRUE(rec.wait_for_output("view: serving", 120)) << rec.out() << rec.err();
    EXPECT_EQ(rec.stop(SIGINT), 0) << rec.err();
  }
  EXPECT_EQ(test::slurp(quiet), csv);
  EXPECT_EQ(blocks(dir.path("quiet.calib.yaml")), blocks(dir.path("plain.calib.yaml")));

  // A page that connects and stops reading for 10 s while the stream is piped in over them;
  // another client is served all along.
  const std::string slow = dir.path("slow.csv");
  {
    Background rec(dir, {"record", "--stdin", "-q", "-o", slow, "--view"});
    const int port = rec.wait_for_port();
    ASSERT_GT(port, 0) << rec.err();
    auto stalled = std::make_unique<test::StalledClient>(port, "/events");
    ASSERT_TRUE(stalled->connected());
    const auto t0 = std::chrono::steady_clock::now();
    constexpr int kChunks = 50;  // 10 s in 0.2 s steps
    double worst_state_s = 0;
    for (int i = 0; i < kChunks; ++i) {
      const std::size_t a = csv.size() * i / kChunks, b = csv.size() * (i + 1) / kChunks;
      ASSERT_TRUE(rec.write_stdin(csv.substr(a, b - a))) << rec.err();
      const auto q = std::chrono::steady_clock::now();
      EXPECT_EQ(http_get(port, "/state", 5).status, 200);
      worst_state_s =
          std::max(worst_state_s,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - q).count());
      std::this_thread::sleep_until(t0 + std::chrono::milliseconds(200 * (i + 1)));
    }
    // Another page gets its state at once (within 1 s: the stalled one would hold it for the
    // 5 s write timeout if it could).
    EXPECT_LT(worst_state_s, 1.0);
    stalled.reset();
    rec.close_stdin();
    ASSERT_TRUE(rec.wait_for_output("view: serving", 120)) << rec.out() << rec.err();
    const auto final_state = http_get(port, "/state");
    EXPECT_EQ(test::json_field(final_state.body, "done"), "true");
    EXPECT_EQ(test::json_field(final_state.body, "report"), "true");
    EXPECT_EQ(http_get(port, "/report").status, 200);
    EXPECT_EQ(rec.stop(SIGINT), 0) << rec.err();
  }
  EXPECT_EQ(test::slurp(slow), csv);
  EXPECT_EQ(blocks(dir.path("slow.calib.yaml")), blocks(dir.path("plain.calib.yaml")));
}

TEST_F(ViewCli, AnAddressNotLoopbackAndAPortInUseAreRefusedInOneLine) {
  const std::string out = dir.path("x.csv");
  const auto any = test::run_cli_from("record --stdin -o " + out + " --view 0.0.0.0:0", sim);
  EXPECT_EQ(any.exit_code, 2);
  EXPECT_NE(any.err.find("--view 0.0.0.0:0: not a loopback address"), std::string::npos) << any.err;
  EXPECT_EQ(test::count_of(any.err, "\n"), 1u) << any.err;
  EXPECT_FALSE(std::filesystem::exists(out));

  auto held = std::make_unique<test::HeldPort>();
  ASSERT_GT(held->port(), 0);
  const std::string where = "127.0.0.1:" + std::to_string(held->port());
  const auto used = test::run_cli_from("record --stdin -o " + out + " --view " + where, sim);
  EXPECT_EQ(used.exit_code, 2);
  EXPECT_NE(used.err.find("--view " + where + ": is in use"), std::string::npos) << used.err;
  EXPECT_EQ(test::count_of(used.err, "\n"), 1u) << used.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  const auto view = run_cli("view " + sim + " --view " + where);
  EXPECT_EQ(view.exit_code, 2);
  EXPECT_NE(view.err.find(where + ": is in use"), std::string::npos) << view.err;
  held.reset();  // the port free again for what follows

  const auto lone = test::run_cli_from("record --stdin -o " + out + " --view-any", sim);
  EXPECT_EQ(lone.exit_code, 2);
  EXPECT_NE(lone.err.find("--view-any"), std::string::npos) << lone.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(ViewCli, ViewOfAFinishedLogIsItsReplayAndItsCalibration) {
  Background v(dir, {"view", sim});
  const int port = v.wait_for_port(120);
  ASSERT_GT(port, 0) << v.err();
  io::ReadOptions ro;
  const io::ImuLog log = io::read_log(sim, ro);
  const view::Replay r = view::replay(log, {}, view::replay_step(log.duration_s()), sim);
  // The end: the replay's last state, done, with calibrate's figures.
  const std::string end = http_get(port, "/state").body;
  EXPECT_EQ(test::json_field(end, "done"), "true");
  EXPECT_EQ(std::stoul(test::json_field(end, "coverage.poses")), r.states.back().poses);
  EXPECT_EQ(std::stoi(test::json_field(end, "coverage.cells_covered")),
            r.states.back().cells_covered);
  const std::string cal = dir.path("c.yaml");
  ASSERT_EQ(run_cli("calibrate -q " + sim + " -o " + cal).exit_code, 0);
  const models::ImuCalibration c = io::read_calibration(cal);
  for (int k = 0; k < 3; ++k) {
    // JSON's numbers are the shortest that read back to the same double, as the file's are.
    EXPECT_EQ(
        std::stod(test::json_field(end, "calibration.accelerometer.bias." + std::to_string(k))),
        c.accelerometer->model.bias[k]);
    EXPECT_EQ(std::stod(test::json_field(end, "calibration.gyroscope.bias." + std::to_string(k))),
              c.gyroscope->model.bias[k]);
  }
  // Half way: the state kept there.
  const std::size_t i = r.states.size() / 2;
  const std::string half = http_get(port, "/state?t=" + std::to_string(r.t_s[i])).body;
  EXPECT_EQ(test::json_field(half, "done"), "false");
  EXPECT_EQ(std::stoul(test::json_field(half, "coverage.poses")), r.states[i].poses);
  EXPECT_EQ(test::json_field(half, "hold.state"), capture::to_string(r.states[i].state));
  EXPECT_EQ(http_get(port, "/report").status, 200);
  EXPECT_EQ(v.stop(SIGTERM), 0) << v.err();
}

}  // namespace
}  // namespace plumb
