// Data safety, end to end, by class: no input is written over (through links and
// standard input too), two outputs never share a file, devices and pipes are written through
// and never replaced, reads are bounded while reading, no option value aborts, duplicated
// keys are refused, temporary files are unique and removed on interruption, careless values
// are refused, and the messages say what was seen. Every file is in a temporary folder; the
// only paths outside it are /dev/null, /dev/zero and /dev/full, read or written through.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "support/test_support.hpp"

namespace plumb {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::run_cli;
using test::slurp;
using test::TempDir;

// `script` in bash, with `plumb` standing for the binary under test; stdout and stderr kept.
CliResult shell(const std::string& script) {
  TempDir tmp;
  // An alias, not a function: `plumb ... &` must make the binary itself the job ($! its pid).
  const std::string file =
      tmp.write("script.sh", "shopt -s expand_aliases\nalias plumb='" + std::string(PLUMB_CLI) +
                                 "'\n" + script + "\n");
  const std::string out = tmp.path("stdout"), err = tmp.path("stderr");
  const int status = std::system(("bash " + file + " >" + out + " 2>" + err).c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// The bundled example and its true calibration: read, never written (the tests that try to
// write over an input work on copies in their own folder).
class DataSafety : public ::testing::Test {
 protected:
  // A copy of the calibration in `d` (tests that may damage it work on their own).
  static std::string copy_cal(const TempDir& d, const std::string& name = "c.yaml") {
    return d.write(name, slurp(cal_));
  }
  static void expect_refused(const CliResult& r, int code, const std::string& message) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  // The largest resident size of any command this test ran (each test is its own process):
  // an unbounded read of /dev/zero or of a 300 kB line would show here.
  static void expect_small_peak_memory() {
    rusage usage{};
    getrusage(RUSAGE_CHILDREN, &usage);
    EXPECT_LT(usage.ru_maxrss, 256L << 10) << "peak memory [KiB] of the tool";
  }
  static std::string hidden_files(const std::string& dir) {
    std::string names;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().starts_with("."))
        names += e.path().filename().string() + " ";
    return names;
  }

  static inline const std::string log_ =
      std::string(PLUMB_SOURCE_DIR) + "/examples/mems_protocol.csv";
  static inline const std::string cal_ =
      std::string(PLUMB_SOURCE_DIR) + "/examples/mems_protocol_truth.yaml";
};

// ---- inputs other than the log are never written over ----

TEST_F(DataSafety, ApplyRefusesToWriteItsLogOverItsCalibration) {
  TempDir d;
  const std::string c = copy_cal(d), before = slurp(c);
  expect_refused(run_cli("apply " + c + " " + log_ + " -o " + c), 2, "refusing to write");
  EXPECT_EQ(slurp(c), before);
}

TEST_F(DataSafety, InputsAreProtectedThroughSymbolicAndHardLinks) {
  TempDir d;
  const std::string c = copy_cal(d), before = slurp(c);
  fs::create_symlink(c, d.path("soft.yaml"));
  fs::create_hard_link(c, d.path("hard.yaml"));
  for (const char* link : {"soft.yaml", "hard.yaml"}) {
    SCOPED_TRACE(link);
    expect_refused(run_cli("apply " + c + " " + log_ + " -o " + d.path(link)), 2,
                   "refusing to write");
    EXPECT_EQ(slurp(c), before);
  }
  EXPECT_TRUE(fs::is_symlink(d.path("soft.yaml")));
}

TEST_F(DataSafety, CalibrateRefusesToWriteOverItsCompareAndAccelFromFiles) {
  TempDir d;
  const std::string c = copy_cal(d), before = slurp(c);
  expect_refused(run_cli("calibrate -q " + log_ + " -o " + c + " --compare " + c), 2,
                 "refusing to write");
  expect_refused(run_cli("calibrate -q " + log_ + " --accel-from " + c + " -o " + c), 2,
                 "refusing to write");
  expect_refused(run_cli("calibrate -q " + log_ + " --report " + c + " --compare " + c), 2,
                 "refusing to write");
  EXPECT_EQ(slurp(c), before);
}

TEST_F(DataSafety, NoiseAndExportRefuseToWriteOverTheirInputs) {
  TempDir d;
  const std::string c = copy_cal(d), before = slurp(c);
  expect_refused(run_cli("export " + c + " -f json -o " + c), 2, "refusing to write");
  expect_refused(run_cli("noise -q " + log_ + " --calibration " + c + " --csv " + c), 2,
                 "refusing to write");
  EXPECT_EQ(slurp(c), before);
}

TEST_F(DataSafety, RecordRefusesToTruncateTheFileOnItsStandardInput) {
  TempDir d;
  const std::string g = d.write("g.csv", slurp(log_));
  const auto r = shell("plumb record --stdin -o " + g + " < " + g);
  expect_refused(r, 2, "standard input");
  EXPECT_EQ(slurp(g), slurp(log_)) << "the input was truncated";
}

// ---- two outputs on one path ----

TEST_F(DataSafety, TwoOutputsOnOnePathAreRefusedBeforeAnyWork) {
  TempDir d;
  const std::string same = d.path("same");
  expect_refused(run_cli("calibrate -q " + log_ + " -o " + same + " --report " + same), 2,
                 "two outputs");
  expect_refused(run_cli("noise -q " + log_ + " -o " + same + " --csv " + same), 2, "two outputs");
  expect_refused(run_cli("simulate -q -o " + same + " --truth " + same), 2, "two outputs");
  // Two spellings of one new file.
  expect_refused(run_cli("simulate -q -o " + same + " --truth " + d.path("./same")), 2,
                 "two outputs");
  EXPECT_FALSE(fs::exists(same));
  EXPECT_EQ(hidden_files(d.path("")), "");
}

// ---- devices, pipes and links are written through, never replaced ----

TEST_F(DataSafety, DeviceNodesStayDevices) {
  const auto r = run_cli("export " + cal_ + " -f json -o /dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST_F(DataSafety, AFullDeviceIsAClearWriteError) {
  TempDir d;
  fs::create_symlink("/dev/full", d.path("full"));
  expect_refused(run_cli("export " + cal_ + " -f json -o " + d.path("full")), 2,
                 "No space left on device");
  EXPECT_TRUE(fs::is_symlink(d.path("full")));
  EXPECT_EQ(fs::read_symlink(d.path("full")), "/dev/full");
}

TEST_F(DataSafety, AFifoAndASymlinkToItAreWrittenThrough) {
  TempDir d;
  const std::string fifo = d.path("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink(fifo, d.path("link"));
  for (const char* target : {"pipe", "link"}) {
    SCOPED_TRACE(target);
    const auto r = shell("cat " + fifo + " > " + d.path("got") + " & plumb export " + cal_ +
                         " -f json -o " + d.path(target) + "; rc=$?; wait; exit $rc");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(slurp(d.path("got")).find("\"accelerometer\""), std::string::npos);
    struct stat st {};
    ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
  }
  EXPECT_TRUE(fs::is_symlink(d.path("link")));
}

TEST_F(DataSafety, ASymlinkToAFileKeepsTheLinkAndReplacesTheFile) {
  TempDir d;
  const std::string target = d.write("real.json", "old");
  fs::create_symlink(target, d.path("link.json"));
  ASSERT_EQ(run_cli("export " + cal_ + " -f json -o " + d.path("link.json")).exit_code, 0);
  EXPECT_TRUE(fs::is_symlink(d.path("link.json")));
  EXPECT_NE(slurp(target).find("\"accelerometer\""), std::string::npos);
}

TEST_F(DataSafety, DashIsStandardOutput) {
  const auto r = run_cli("apply " + cal_ + " " + log_ + " -q -o -");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(test::count_of(r.out, "\n"), 1000u);
  EXPECT_FALSE(fs::exists("-"));
}

TEST_F(DataSafety, AFolderAsOutputIsRefused) {
  TempDir d;
  expect_refused(run_cli("export " + cal_ + " -f json -o " + d.path("")), 2, "is a directory");
}

// ---- reads are bounded while reading ----

TEST_F(DataSafety, EndlessAndHugeSmallFilesAreRefusedWithinTheirLimit) {
  TempDir d;
  std::string big(3u << 20, ' ');
  big.replace(0, 20, "format: plumb-calib");
  const std::string huge_yaml = d.write("huge.yaml", big), huge_calib = d.write("huge.calib", big);
  fs::create_symlink("/dev/zero", d.path("zero.calib"));
  for (const std::string& cal : {std::string("/dev/zero"), huge_yaml}) {
    SCOPED_TRACE(cal);
    expect_refused(run_cli("apply " + cal + " " + log_ + " -o " + d.path("out.csv")), 2,
                   "larger than");
    expect_refused(run_cli("compare " + cal + " " + cal_ + " " + log_), 2, "larger than");
  }
  // imu_tk's .calib reader has the same limit.
  for (const std::string& cal : {d.path("zero.calib"), huge_calib}) {
    SCOPED_TRACE(cal);
    expect_refused(run_cli("calibrate -q " + log_ + " --accel-from " + cal), 2, "larger than");
  }
  EXPECT_FALSE(fs::exists(d.path("out.csv")));
  expect_small_peak_memory();
}

TEST_F(DataSafety, RecordRefusesALineWithoutEndAndKeepsWhatWasSaved) {
  TempDir d;
  std::string head = slurp(log_).substr(0, 20000);
  head.resize(head.rfind('\n') + 1);
  // Nothing before the long run, the header alone, some hundred lines: the message counts the
  // lines the saved file holds (not the long run's 4096-byte pieces the parser counted).
  for (const std::string& before : {std::string(), head.substr(0, head.find('\n') + 1), head}) {
    const auto lines = std::count(before.begin(), before.end(), '\n');
    SCOPED_TRACE(lines);
    const std::string in = d.write("in.csv", before + std::string(300000, '1'));
    const std::string out = d.path("s.csv");
    const auto r = shell("plumb record --stdin --until-complete -o " + out + " < " + in);
    expect_refused(r, 2, "without a line end");
    EXPECT_EQ(slurp(out), before);
    const std::string said = lines == 1
                                 ? "(the 1 line before is saved in "
                                 : "(the " + std::to_string(lines) + " lines before are saved in ";
    EXPECT_NE(r.err.find(said), std::string::npos) << r.err;
  }
  expect_small_peak_memory();
}

// ---- no option value aborts ----

TEST_F(DataSafety, OutOfRangeOptionsAreRefusedNotAborted) {
  TempDir d;
  for (const std::string& args :
       {"inspect " + log_ + " --window 0", "inspect " + log_ + " --window -1",
        "inspect " + log_ + " --min-pose -5", "simulate -q --rate 1e9 -o " + d.path("a.csv"),
        "simulate -q --hold -1 --still-start -5 -o " + d.path("b.csv"),
        "simulate-still -q --hours 1e9 -o " + d.path("c.csv"),
        "simulate-still -q --acc-noise -1 -o " + d.path("c.csv"), "calibrate -q " + log_ + " -o ''",
        std::string("plan --hold 0")}) {
    SCOPED_TRACE(args);
    const auto r = run_cli(args);
    EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << r.exit_code << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(fs::is_empty(d.path("")));
}

// ---- wrong results from accepted input ----

TEST_F(DataSafety, ADuplicatedKeyIsRefusedNamingBothLines) {
  TempDir d;
  std::string text = slurp(cal_);
  const auto at = text.find("  output_units:");
  ASSERT_NE(at, std::string::npos);
  const auto eol = text.find('\n', at);
  text.insert(eol + 1, "  output_units: m/s^2\n");
  const std::string c = d.write("dup.yaml", text);
  const auto r = run_cli("apply " + c + " " + log_ + " -o " + d.path("out.csv"));
  expect_refused(r, 2, "given twice (first at line");
  EXPECT_FALSE(fs::exists(d.path("out.csv")));
}

// Nested aliases: a few hundred bytes that expand to 10^9 nodes for anything that walks the
// document. Every YAML file plumb reads (a calibration for apply, export and track, a Kalibr
// noise file for export and track) refuses anchors and aliases at once, naming the line.
static std::string alias_bomb(const std::string& key) {
  std::string t = key + ":\n  a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i < 9; ++i) {
    t += fmt::format("  a{}: &a{} [", i, i);
    for (int k = 0; k < 10; ++k) t += fmt::format("{}*a{}", k ? ", " : "", i - 1);
    t += "]\n";
  }
  return t;
}

TEST_F(DataSafety, YamlAliasesAreRefusedInEveryYamlFileRead) {
  TempDir d;
  const std::string cal = d.write("bomb.yaml", slurp(cal_) + alias_bomb("extra"));
  const std::string noise =
      d.write("imu.yaml", alias_bomb("imu0") + "accelerometer_noise_density: 0.001\n");
  const std::string plain = copy_cal(d);
  const std::vector<std::string> commands = {
      "apply " + cal + " " + log_ + " -o " + d.path("out.csv"),
      "export " + cal + " -f json -o " + d.path("out.json"),
      "track " + log_ + " -c " + cal + " -o " + d.path("track.csv"),
      "export " + plain + " -f kalibr --noise " + noise + " -o " + d.path("kalibr.yaml"),
      "track " + log_ + " -c " + plain + " --noise " + noise + " -o " + d.path("track.csv")};
  for (const auto& c : commands) {
    const auto r = run_cli(c, 20);
    expect_refused(r, 2, "YAML anchors are not accepted");
    EXPECT_NE(r.err.find("line "), std::string::npos) << c << ": " << r.err;
  }
  for (const char* out : {"out.csv", "out.json", "track.csv", "kalibr.yaml"})
    EXPECT_FALSE(fs::exists(d.path(out))) << out;
}

// ---- concurrency and interruption ----

TEST_F(DataSafety, TwoWritersOfOnePathBothSucceedWithAWholeFile) {
  TempDir d;
  const std::string args = "simulate-still -q --hours 0.02 --seed 1 -o ";
  ASSERT_EQ(run_cli(args + d.path("alone.csv")).exit_code, 0);
  const std::string out = d.path("same.csv"), one = "plumb " + args + out;
  const auto r = shell(one + " & a=$!; " + one + " & b=$!; wait $a; ra=$?; wait $b; rb=$?; " +
                       "exit $((ra + rb))");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(out), slurp(d.path("alone.csv")));
  EXPECT_EQ(hidden_files(d.path("")), "");
}

TEST_F(DataSafety, AnInterruptedCommandLeavesNoTemporaryFile) {
  TempDir d;
  // A raw-counts still log of a few MB and the bundled example's true calibration (counts).
  const std::string log = d.path("still.csv");
  ASSERT_EQ(run_cli("simulate-still -q --hours 0.05 --acc-lsb-per-g 16384 "
                    "--gyro-lsb-per-dps 131 -o " +
                    log)
                .exit_code,
            0);
  const std::string fifo = d.path("log.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string outdir = d.path("out");
  fs::create_directory(outdir);
  for (const char* sig : {"INT", "TERM"}) {
    SCOPED_TRACE(sig);
    // The writer sends the log and holds the pipe open: apply waits with its output open.
    const auto r = shell("(cat " + log + "; sleep 4) > " + fifo + " & w=$!; plumb apply " + cal_ +
                         " " + fifo + " -q -o " + outdir + "/x.csv & p=$!; sleep 1.5; ls -a " +
                         outdir + "; kill -" + sig + " $p; wait $p; rc=$?; kill $w; exit $rc");
    EXPECT_NE(r.exit_code, 0) << "apply was not interrupted: " << r.err;
    EXPECT_NE(r.out.find(".x.csv."), std::string::npos) << "no temporary file while writing";
    EXPECT_EQ(hidden_files(outdir), "") << "temporary files left";
    EXPECT_FALSE(fs::exists(outdir + "/x.csv"));
  }
}

// ---- messages ----

TEST_F(DataSafety, AFolderAsALogSaysSo) {
  TempDir d;
  expect_refused(run_cli("calibrate -q " + d.path("")), 2, "is a directory");
}

TEST_F(DataSafety, ADecimalCommaIsNamed) {
  TempDir d;
  // A spreadsheet's export in a comma-decimal locale: ';' between fields.
  std::string csv = "t;ax;ay;az\n";
  for (int i = 0; i < 200; ++i) csv += std::to_string(i) + ";0,01;-0,02;1,01\n";
  expect_refused(run_cli("calibrate -q " + d.write("comma.csv", csv)), 2, "decimal comma");
}

}  // namespace
}  // namespace plumb
