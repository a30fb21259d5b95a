// plumb record end to end: the simulator streams a protocol recording into a pseudo-terminal
// as fast as it is read; plumb record on the slave side captures it live, stops when the
// protocol is complete and calibrates. Unplugging (closing the master) keeps every line.
// The live display is driven under tmux at 80x24 and captured.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "plumb/core/units.hpp"
#include "plumb/history/store.hpp"
#include "plumb/io/calibration_file.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

// A pseudo-terminal pair; the slave is held open in raw mode so data written before plumb
// opens it waits in the slave's input queue untouched (no echo, no line editing).
class Pty {
 public:
  Pty() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) return;
    slave_name_ = ::ptsname(master_);
    // Close-on-exec: plumb (run through a shell) must not inherit the master, or closing it
    // here would not unplug anything.
    ::fcntl(master_, F_SETFD, FD_CLOEXEC);
    slave_ = ::open(slave_name_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    termios t{};
    ::tcgetattr(slave_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave_, TCSANOW, &t);
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() {
    close_master();
    if (slave_ >= 0) ::close(slave_);
  }
  [[nodiscard]] bool ok() const { return master_ >= 0 && slave_ >= 0; }
  [[nodiscard]] const std::string& slave() const { return slave_name_; }

  // Writes `data` as fast as the reader takes it; returns early when `stop` is set.
  void write_all(const std::string& data, const std::atomic<bool>& stop) {
    std::size_t pos = 0;
    while (pos < data.size() && !stop) {
      pollfd p{master_, POLLOUT, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t w =
          ::write(master_, data.data() + pos, std::min<std::size_t>(4096, data.size() - pos));
      if (w > 0) pos += static_cast<std::size_t>(w);
    }
  }
  // Waits until the reader has taken every byte written (the slave's input queue is empty).
  bool drained(double timeout_s) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    // Empty three times running: bytes still on their way through the pty's flip buffer
    // show up within a few milliseconds.
    int empty = 0;
    while (std::chrono::steady_clock::now() < until) {
      int queued = 0;
      empty = ::ioctl(slave_, FIONREAD, &queued) == 0 && queued == 0 ? empty + 1 : 0;
      if (empty >= 3) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  // Unplugs: the reader sees the port hang up.
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1, slave_ = -1;
  std::string slave_name_;
};

// The simulated recording's lines whose time is below `until_s`, header included.
std::string lines_until(const std::string& csv, double until_s) {
  std::istringstream in(csv);
  std::string line, out;
  std::getline(in, line);
  out += line + "\n";
  while (std::getline(in, line)) {
    if (std::stod(line.substr(0, line.find(','))) >= until_s) break;
    out += line + "\n";
  }
  return out;
}

class RecordCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(pty.ok()) << "no pseudo-terminals here";
    rec = dir.path("sim.csv");
    truth = dir.path("truth.yaml");
    auto sim = run_cli("simulate -q -o " + rec + " --truth " + truth + " --seed 5");
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    csv = test::slurp(rec);
  }
  TempDir dir;
  Pty pty;
  std::string rec, truth, csv;
};

TEST_F(RecordCli, StreamsAProtocolThroughAPtyUntilCompleteAndCalibrates) {
  std::atomic<bool> stop{false};
  std::thread writer([&] { pty.write_all(csv, stop); });
  const std::string saved = dir.path("session.csv"), cal = dir.path("cal.yaml");
  const auto r = run_cli("record --port " + pty.slave() + " --until-complete --timeout 60s -o " +
                         saved + " --calibration " + cal);
  stop = true;
  writer.join();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("record: ended: the protocol is complete"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("record: 20 poses"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("accelerometer: 20 poses"), std::string::npos) << r.out;
  // The saved stream is the simulator's, line for line, up to where plumb stopped.
  const std::string got = test::slurp(saved);
  ASSERT_GT(got.size(), 1000u);
  EXPECT_EQ(got, csv.substr(0, got.size()));

  const auto c = io::read_calibration(cal);
  const auto t = io::read_calibration(truth);
  ASSERT_TRUE(c.accelerometer && t.accelerometer && c.gyroscope && t.gyroscope);
  const auto& m = c.accelerometer->model;
  const auto& mt = t.accelerometer->model;
  const Eigen::Vector3d scale_err = m.scale.cwiseQuotient(mt.scale) - Eigen::Vector3d::Ones();
  const Eigen::Vector3d nonorth_err = m.nonorthogonality - mt.nonorthogonality;
  const Eigen::Vector3d bias_err = m.bias - mt.bias;
  // The truth maps counts to deg/s, the calibration to rad/s.
  const Eigen::Matrix3d gyro_err =
      c.gyroscope->model.matrix *
          gyro_factor(c.gyroscope->model.output_units, t.gyroscope->model.output_units) -
      t.gyroscope->model.matrix;
  const double gyro_rel = gyro_err.cwiseAbs().maxCoeff() / t.gyroscope->model.matrix.norm();
  std::cout << "[ record ] accel: max |scale ratio - 1| " << scale_err.cwiseAbs().maxCoeff()
            << ", max |nonorth err| " << nonorth_err.cwiseAbs().maxCoeff()
            << " rad, max |bias err| " << bias_err.cwiseAbs().maxCoeff()
            << " counts; gyro: max |M err| / |M| " << gyro_rel << "\n"
            << r.out;
  // Default simulation noise (150 ug/sqrt(Hz)) over 20 poses: about 1e-4 on scales and
  // angles, a few counts of bias (16384 per g); the gyro matrix to a few parts in 1e3.
  EXPECT_TRUE(test::near_vec(Eigen::Vector3d::Zero(), scale_err, 5e-4));
  EXPECT_TRUE(test::near_vec(Eigen::Vector3d::Zero(), nonorth_err, 1e-3));
  EXPECT_TRUE(test::near_vec(Eigen::Vector3d::Zero(), bias_err, 10.0));
  EXPECT_LT(gyro_rel, 5e-3);
}

TEST_F(RecordCli, UnpluggedMidStreamKeepsEverythingAndSaysWhatWasMissing) {
  // The still start and five poses, then the cable is pulled.
  const std::string part = lines_until(csv, 30.0 + 5 * 6.0);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    pty.write_all(part, stop);
    if (pty.drained(30)) pty.close_master();
  });
  const std::string saved = dir.path("session.csv"), cal = dir.path("cal.yaml");
  const auto r = run_cli("record --port " + pty.slave() + " --until-complete --timeout 60s -o " +
                         saved + " --calibration " + cal);
  stop = true;
  writer.join();
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("record: ended: end of input"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("protocol incomplete; missing: 14 more poses (6 of 20)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("the recording ended before the protocol was complete"), std::string::npos)
      << r.err;
  EXPECT_EQ(test::slurp(saved), part);  // every line written before the unplug
  EXPECT_FALSE(std::filesystem::exists(cal));
}

TEST_F(RecordCli, StdinToTheEndWithBadLinesCounted) {
  // A half line at connect (preamble to the layout), two bad lines later: counted, kept.
  std::string noisy = "0,15723,34\n" + lines_until(csv, 60.0);
  noisy.insert(noisy.find('\n', 5000) + 1, "1.2.3,oops\n");
  noisy.insert(noisy.find('\n', 90000) + 1, "5.5,1,2\n");
  const std::string in = dir.write("in.csv", noisy);
  const std::string saved = dir.path("session.csv"), out = dir.path("out"), err = dir.path("err");
  const int status = std::system((std::string(PLUMB_CLI) + " record --stdin -o " + saved + " < " +
                                  in + " > " + out + " 2> " + err)
                                     .c_str());
  const std::string o = test::slurp(out);
  EXPECT_EQ(WEXITSTATUS(status), 3) << o << test::slurp(err);  // the input ends too early
  EXPECT_NE(o.find("record: ended: end of input"), std::string::npos) << o;
  EXPECT_NE(o.find("(2 bad, first: line "), std::string::npos) << o;
  EXPECT_EQ(test::slurp(saved), noisy);
}

// record and calibrate share one pipeline and one mapping to the file: the calibration record
// writes of what it saved equals calibrate's of the same file, block for block.
TEST_F(RecordCli, WritesTheBlocksCalibrateWritesOfTheSavedFile) {
  const std::string saved = dir.path("session.csv"), out = dir.path("out");
  const int status = std::system((std::string(PLUMB_CLI) + " record --stdin -q -o " + saved +
                                  " < " + rec + " > " + out + " 2>&1")
                                     .c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << test::slurp(out);
  const std::string by_record = dir.path("session.calib.yaml");
  const std::string by_calibrate = dir.path("calibrate.yaml");
  const auto c = run_cli("calibrate -q " + saved + " -o " + by_calibrate);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  // The files differ in their generator line only.
  auto blocks = [](const std::string& path) {
    std::istringstream in(test::slurp(path));
    std::string line, kept;
    while (std::getline(in, line))
      if (line.rfind("generator:", 0) != 0) kept += line + "\n";
    return kept;
  };
  const std::string a = blocks(by_record), b = blocks(by_calibrate);
  EXPECT_NE(a.find("accelerometer:"), std::string::npos) << a;
  EXPECT_NE(a.find("rmse_held_out:"), std::string::npos) << a;
  EXPECT_NE(a.find("gyroscope:"), std::string::npos) << a;
  EXPECT_EQ(a, b);
  // Without --until-complete, standard input is read to its end (the README's rule), not
  // cut where the protocol became complete.
  EXPECT_EQ(test::slurp(saved), csv);
}

// --store adds the calibrated session to the store, as calibrate --store does.
TEST_F(RecordCli, StoreAddsTheCalibratedSession) {
  const std::string saved = dir.path("session.csv"), out = dir.path("out");
  const std::string db = dir.path("cal.db");
  const int status =
      std::system((std::string(PLUMB_CLI) + " record --stdin -q -o " + saved + " --store " + db +
                   " --device imu-3 < " + rec + " > " + out + " 2>&1")
                      .c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << test::slurp(out);
  EXPECT_NE(test::slurp(out).find("added session 1 of imu-3 to " + db), std::string::npos);
  const history::Store store(db, history::Store::Access::kRead);
  const auto sessions = store.sessions("imu-3");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].recording.log_name, saved);
  EXPECT_EQ(io::to_yaml(*sessions[0].calibration),
            io::to_yaml(io::read_calibration(dir.path("session.calib.yaml"))));
}

std::string tmux(const std::string& socket, const std::string& args) {
  const std::string cmd = "tmux -L " + socket + " -f /dev/null " + args + " 2>&1";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

TEST_F(RecordCli, LiveDisplayIsReadableAt80x24UnderTmux) {
  if (std::system("which tmux >/dev/null 2>&1") != 0)
    PLUMB_SKIP_UNLESS_CI("skipped: tmux not installed (apt-get install tmux)");
  const std::string socket = "plumb-record-test-" + std::to_string(::getpid());
  const std::string saved = dir.path("session.csv"), cal = dir.path("cal.yaml");
  const std::string done = dir.path("done");
  // The still start and eight poses; the stream then stays open, as a device on the desk.
  const std::string part = lines_until(csv, 30.0 + 8 * 6.0 + 3.0);
  std::atomic<bool> stop{false};
  std::thread writer([&] { pty.write_all(part, stop); });
  tmux(socket, "new-session -d -x 80 -y 24 \"TERM=xterm " + std::string(PLUMB_CLI) +
                   " record --port " + pty.slave() + " -o " + saved + " --calibration " + cal +
                   "; echo exit \\$? > " + done + "; sleep 30\"");
  // Wait until plumb has saved every line and redrawn.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until && std::filesystem::exists(saved) &&
         std::filesystem::file_size(saved) < part.size())
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  while (std::chrono::steady_clock::now() < until && !std::filesystem::exists(saved))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  while (std::chrono::steady_clock::now() < until &&
         std::filesystem::file_size(saved) < part.size())
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const std::string screen = tmux(socket, "capture-pane -p");
  std::cout << "[ tmux 80x24 ]\n" << screen << "[ end ]\n";
  // Enter stops the recording and calibrates what there is.
  tmux(socket, "send-keys Enter");
  while (std::chrono::steady_clock::now() < until && !std::filesystem::exists(done))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string after = tmux(socket, "capture-pane -p");
  tmux(socket, "kill-server");
  stop = true;
  writer.join();

  std::istringstream in(screen);
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_LE(line.size(), 80u) << line;
  }
  EXPECT_LE(rows, 24);
  EXPECT_NE(screen.find("plumb record"), std::string::npos);
  EXPECT_NE(screen.find("state:"), std::string::npos);
  EXPECT_NE(screen.find("poses:     9 of 20"), std::string::npos);
  EXPECT_NE(screen.find("coverage:"), std::string::npos);
  EXPECT_NE(screen.find("residual:  none yet: 9 poses fit the 9 parameters exactly"),
            std::string::npos);
  EXPECT_NE(screen.find("next:      turn the sensor so that"), std::string::npos);
  EXPECT_NE(screen.find("+X+Y"), std::string::npos);
  EXPECT_NE(screen.find("missing: 11 more poses"), std::string::npos);
  EXPECT_NE(screen.find("Enter: stop and calibrate"), std::string::npos);
  EXPECT_EQ(screen.find('\x1b'), std::string::npos) << "raw escape codes on screen";
  EXPECT_TRUE(std::filesystem::exists(done));
  EXPECT_NE(after.find("record: ended: Enter pressed"), std::string::npos) << after;
}

}  // namespace
}  // namespace plumb
