// The live page in a real browser: a simulated protocol piped slowly into
// `plumb record --stdin --view --display always`, paused at three moments (the still start,
// half way, the end), the page loaded each time by headless Chromium (Debian's `chromium`)
// with ?once (one /state, no stream, so --dump-dom returns) for its DOM and a screenshot. The
// page's pose count, covered cells and hold state equal /state's JSON and the terminal
// display's at that moment; the final page's calibration figures equal the saved file's to
// the six significant digits the page shows. Screenshots are kept under the build folder
// (test-artefacts/view/). Skipped, saying so, when chromium is not installed.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "plumb/io/calibration_file.hpp"
#include "plumb/sim/mag_simulator.hpp"
#include "support/chromium.hpp"
#include "support/test_support.hpp"
#include "view/view_support.hpp"

namespace plumb {
namespace {

// Chromium headless on `url`, served from loopback.
std::string chromium(const std::string& exe, const test::TempDir& dir, const std::string& flags,
                     const std::string& url) {
  return test::run_chromium(exe, dir, flags, url, test::PageNetwork::kLoopback);
}

// The text of the element with id `id` in a dumped DOM.
std::string by_id(const std::string& dom, const std::string& id) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("id=\"" + id + "\"[^>]*>([^<]*)<"))) return "<none>";
  return m[1];
}

// The last value the terminal display showed after `label` ("poses:     3 of 20" -> "3").
std::string terminal_figure(const std::string& out, const std::string& label) {
  const auto p = out.rfind(label);
  if (p == std::string::npos) return "<none>";
  std::istringstream in(out.substr(p + label.size()));
  std::string v;
  in >> v;
  return v;
}

std::filesystem::path artefacts() {
  const auto d = std::filesystem::path(PLUMB_CLI).parent_path() / "test-artefacts" / "view";
  std::filesystem::create_directories(d);
  return d;
}

class ViewInBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    exe = test::find_chromium();
    if (exe.empty()) PLUMB_SKIP_UNLESS_CI("skipped: chromium not found on PATH");
    sim = dir.path("sim.csv");
    ASSERT_EQ(test::run_cli("simulate -q -o " + sim + " --seed 5").exit_code, 0);
    csv = test::slurp(sim);
  }

  // Waits until /state has parsed `samples` samples (the lines written, the header not).
  std::string state_after(int port, std::size_t samples) {
    std::string body;
    for (int i = 0; i < 200; ++i) {
      body = test::http_get(port, "/state").body;
      if (!body.empty() && test::json_field(body, "stream.samples") == std::to_string(samples))
        return body;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "the state never reached " << samples << " samples: " << body;
    return body;
  }

  // The page at this moment against /state's JSON and the terminal's last frame.
  std::string check_moment(int port, const std::string& json, const test::Background& rec,
                           const std::string& name) {
    const std::string url = fmt::format("http://127.0.0.1:{}/?once", port);
    const std::string dom = chromium(exe, dir, "--dump-dom --virtual-time-budget=5000", url);
    const std::string png = (artefacts() / (name + ".png")).string();
    chromium(
        exe, dir,
        fmt::format("--screenshot='{}' --window-size=1000,1500 --virtual-time-budget=5000", png),
        url);
    EXPECT_GT(std::filesystem::file_size(png), 10000u) << png;
    SCOPED_TRACE(name);
    EXPECT_EQ(by_id(dom, "pose-count"), test::json_field(json, "coverage.poses"));
    EXPECT_EQ(by_id(dom, "cells-covered"), test::json_field(json, "coverage.cells_covered"));
    EXPECT_EQ(by_id(dom, "hold-state"), test::json_field(json, "hold.state"));
    // The terminal draws every 0.1 s; the stream is paused, so its last frame is this moment.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const std::string out = rec.out();
    EXPECT_EQ(terminal_figure(out, "poses:     "), test::json_field(json, "coverage.poses"));
    EXPECT_EQ(terminal_figure(out, "coverage:  "),
              test::json_field(json, "coverage.cells_covered"));
    return dom;
  }

  test::TempDir dir;
  std::string exe, sim, csv;
};

// The first `n` lines of `text` (the header included) and how many there were.
std::string first_lines(const std::string& text, std::size_t n) {
  std::size_t p = 0;
  for (std::size_t i = 0; i < n && p != std::string::npos; ++i) p = text.find('\n', p) + 1;
  return text.substr(0, p);
}

TEST_F(ViewInBrowser, PageAtThreeMomentsIsTheStateAndTheTerminal) {
  const std::string saved = dir.path("session.csv");
  test::Background rec(dir, {"record", "--stdin", "--display", "always", "-o", saved, "--view"});
  const int port = rec.wait_for_port();
  ASSERT_GT(port, 0) << rec.err();
  const std::size_t lines = test::count_of(csv, "\n");
  // Piped in slowly: a hundred lines at a time.
  std::size_t written = 0;
  auto feed_to = [&](std::size_t upto) {
    while (written < upto) {
      const std::size_t next = std::min(upto, written + 100);
      const std::string a = first_lines(csv, written), b = first_lines(csv, next);
      ASSERT_TRUE(rec.write_stdin(b.substr(a.size()))) << rec.err();
      written = next;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  feed_to(301);  // the header and 3 s of the still start
  const std::string start = state_after(port, 300);
  EXPECT_EQ(test::json_field(start, "hold.state"), "still start");
  check_moment(port, start, rec, "start");

  feed_to(lines / 2);
  const std::string half = state_after(port, lines / 2 - 1);
  EXPECT_GT(std::stoi(test::json_field(half, "coverage.poses")), 3);
  check_moment(port, half, rec, "half-way");

  feed_to(lines);
  rec.close_stdin();
  ASSERT_TRUE(rec.wait_for_output("view: serving", 120)) << rec.out() << rec.err();
  const std::string done = test::http_get(port, "/state").body;
  EXPECT_EQ(test::json_field(done, "done"), "true");
  const std::string dom = check_moment(port, done, rec, "done");
  // At phone width (the one-column layout), kept beside the others.
  const std::string phone = (artefacts() / "done-phone.png").string();
  chromium(
      exe, dir,
      fmt::format("--screenshot='{}' --window-size=390,2400 --virtual-time-budget=5000", phone),
      fmt::format("http://127.0.0.1:{}/?once", port));
  EXPECT_GT(std::filesystem::file_size(phone), 10000u) << phone;

  // The calibration's figures on the page against the file record wrote: toPrecision(6) is
  // within half a unit of the sixth significant digit, 5e-6 of the value.
  const models::ImuCalibration cal = io::read_calibration(dir.path("session.calib.yaml"));
  const auto& a = cal.accelerometer->model;
  const auto& g = cal.gyroscope->model;
  std::map<std::string, double> file;
  for (int k = 0; k < 3; ++k) {
    file[fmt::format("accel.bias.{}", k)] = a.bias[k];
    file[fmt::format("accel.scale.{}", k)] = a.scale[k];
    file[fmt::format("accel.nonorthogonality.{}", k)] = a.nonorthogonality[k];
    file[fmt::format("gyro.bias.{}", k)] = g.bias[k];
    for (int j = 0; j < 3; ++j) file[fmt::format("gyro.matrix{}.{}", k, j)] = g.matrix(k, j);
  }
  std::size_t seen = 0;
  const std::regex cell(R"re(data-figure="([a-z0-9.]+)">([^<]+)<)re");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), cell); it != std::sregex_iterator();
       ++it) {
    const std::string key = (*it)[1];
    ASSERT_TRUE(file.count(key)) << key;
    const double shown = std::stod((*it)[2]), truth = file[key];
    EXPECT_LE(std::abs(shown - truth), 5e-6 * std::abs(truth) + 1e-300) << key << " " << shown;
    ++seen;
  }
  EXPECT_EQ(seen, file.size());
  EXPECT_NE(dom.find("href=\"report\""), std::string::npos);
  EXPECT_EQ(dom.find("id=\"report-link\" hidden"), std::string::npos);  // shown
  EXPECT_EQ(rec.stop(SIGINT), 0) << rec.err();
  EXPECT_EQ(test::slurp(saved), csv);
}

// `plumb view` of a finished log: a simulated magnetometer tumble's page outlines the fitted
// ellipsoid in each projection and says its figures, those of /state; the simulated
// protocol's page counts its motions and lists each one.
TEST_F(ViewInBrowser, ReplayDrawsTheEllipsoidAndTheMotions) {
  sim::MagTumbleOptions mo;
  mo.noise = 0.005;
  const auto tumble = sim::simulate_mag_tumble(mo);
  ASSERT_EQ(tumble.log.mag_raw.size(), tumble.log.t_s.size());
  std::string text = "t,ax,ay,az,mx,my,mz\n";
  for (std::size_t i = 0; i < tumble.log.t_s.size(); ++i) {
    const auto& a = tumble.log.accel_raw[i];
    const auto& m = tumble.log.mag_raw[i];
    text += fmt::format("{:.4f},{:.6f},{:.6f},{:.6f},{:.3f},{:.3f},{:.3f}\n", tumble.log.t_s[i],
                        a[0], a[1], a[2], m[0], m[1], m[2]);
  }
  const std::string mag_csv = dir.path("tumble.csv");
  std::ofstream(mag_csv) << text;
  {
    test::Background v(dir, {"view", mag_csv});
    const int port = v.wait_for_port(120);
    ASSERT_GT(port, 0) << v.err();
    const std::string json = test::http_get(port, "/state").body;
    const std::string url = fmt::format("http://127.0.0.1:{}/?once", port);
    const std::string dom = chromium(exe, dir, "--dump-dom --virtual-time-budget=5000", url);
    chromium(exe, dir,
             fmt::format("--screenshot='{}' --window-size=1000,1500 --virtual-time-budget=5000",
                         (artefacts() / "tumble.png").string()),
             url);
    EXPECT_EQ(test::count_of(dom, "class=\"ellipsoid\""), 3u);
    const std::string words = by_id(dom, "mag-fit-text");
    EXPECT_EQ(words.rfind("Fitted ellipsoid", 0), 0u) << words;
    // Six significant digits of the centre's x, as the page rounds it (toPrecision(6) and
    // {:.6g} agree for a number of 1 to 6 digits before the point, as this centre, ~6000).
    const double cx = std::stod(test::json_field(json, "mag.ellipsoid.center.0"));
    EXPECT_NE(words.find(fmt::format("centre x {:.6g}", cx)), std::string::npos) << words;
    EXPECT_EQ(v.stop(SIGTERM), 0) << v.err();
  }
  test::Background v(dir, {"view", sim});
  const int port = v.wait_for_port(120);
  ASSERT_GT(port, 0) << v.err();
  const std::string json = test::http_get(port, "/state").body;
  const std::string dom = chromium(exe, dir, "--dump-dom --virtual-time-budget=5000",
                                   fmt::format("http://127.0.0.1:{}/?once", port));
  const std::string motions = test::json_field(json, "rotation.motions");
  EXPECT_GT(std::stoi(motions), 10);
  EXPECT_EQ(by_id(dom, "rotation-text").rfind(motions + " motions between holds", 0), 0u)
      << by_id(dom, "rotation-text");
  const auto table = dom.find("id=\"motion-table\"");
  ASSERT_NE(table, std::string::npos);
  const std::string rows = dom.substr(table, dom.find("</table>", table) - table);
  EXPECT_EQ(test::count_of(rows, "<tr><td>"), std::stoul(motions));
  EXPECT_EQ(v.stop(SIGTERM), 0) << v.err();
}

}  // namespace
}  // namespace plumb
