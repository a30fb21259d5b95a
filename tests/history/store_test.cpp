// The calibration store: what is added is read back exactly, the recording's time picks the
// calibration, a refused session is kept apart, and what is not a store this plumb reads
// (a text file, a truncated database, another program's, a newer schema, a read-only file)
// is refused with one line naming the file, leaving it as it was.

#include "plumb/history/store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "plumb/core/error.hpp"
#include "plumb/history/parameters.hpp"
#include "plumb/io/calibration_file.hpp"
#include "support/test_support.hpp"

namespace plumb::history {
namespace {

models::ImuCalibration calibration(double bias_x) {
  models::ImuCalibration c;
  models::AccelBlock a;
  a.model.bias << bias_x, -0.002, 0.003;
  a.model.scale << 1.01, 0.99, 1.002;
  a.model.nonorthogonality << 0.001, -0.002, 0.0005;
  a.sigma = models::AccelModel::Params::Constant(1e-4);
  c.accelerometer = a;
  models::GyroBlock g;
  g.model.bias << 0.01, 0.02, -0.03;
  g.sigma = models::GyroModel::Params::Constant(2e-4);
  c.gyroscope = g;
  c.generator = "plumb test";
  return c;
}

Recording recording(const std::string& device, double t) {
  Recording r;
  r.device = device;
  r.log_name = "session.csv";
  r.log_sha256 = std::string(64, 'a');
  r.recorded_unix_s = t;
  r.temp_min_c = 21.5;
  r.temp_max_c = 30.25;
  return r;
}

void exec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(db);
}

// The message of the InputError `f` throws, or a failure.
template <typename F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Store, ReadsBackWhatWasAddedExactly) {
  test::TempDir dir;
  const std::string path = dir.path("cal.db");
  auto groups = parameter_groups(calibration(0.001));
  groups[0].covariance(0, 1) = groups[0].covariance(1, 0) = 3e-9;  // a correlation
  std::int64_t id = 0;
  {
    Store store(path, Store::Access::kReadWrite);
    id = store.add(calibration(0.001), groups, recording("imu-1", 1.7e9));
  }
  const Store store(path, Store::Access::kRead);
  const Session s = store.session(id);
  EXPECT_EQ(s.recording.device, "imu-1");
  EXPECT_EQ(s.recording.log_name, "session.csv");
  EXPECT_EQ(s.recording.recorded_unix_s, 1.7e9);
  EXPECT_EQ(s.recording.temp_min_c, 21.5);
  EXPECT_EQ(s.recording.temp_max_c, 30.25);
  EXPECT_EQ(s.plumb_version, PLUMB_VERSION);
  EXPECT_FALSE(s.refused);
  ASSERT_TRUE(s.calibration);
  EXPECT_EQ(io::to_yaml(*s.calibration), io::to_yaml(calibration(0.001)));
  ASSERT_EQ(s.groups.size(), groups.size());
  for (std::size_t k = 0; k < groups.size(); ++k) {
    EXPECT_EQ(s.groups[k].name, groups[k].name);
    EXPECT_EQ(s.groups[k].unit, groups[k].unit);
    EXPECT_EQ(s.groups[k].names, groups[k].names);
    EXPECT_EQ(s.groups[k].value, groups[k].value);
    EXPECT_EQ(s.groups[k].covariance, groups[k].covariance);
  }
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST(Store, TheRecordingsTimePicksTheCalibration) {
  test::TempDir dir;
  Store store(dir.path("cal.db"), Store::Access::kReadWrite);
  const auto a = store.add(calibration(0.001), {}, recording("imu-1", 100));
  const auto b = store.add(calibration(0.002), {}, recording("imu-1", 200));
  store.add_refused(recording("imu-1", 250), "too few poses");
  store.add(calibration(0.003), {}, recording("imu-2", 150));
  EXPECT_EQ(store.for_time("imu-1", 250)->id, b);  // the refused one is not a calibration
  EXPECT_EQ(store.for_time("imu-1", 199)->id, a);
  EXPECT_FALSE(store.for_time("imu-1", 50));
  EXPECT_EQ(store.devices(), (std::vector<std::string>{"imu-1", "imu-2"}));
  const auto sessions = store.sessions("imu-1");
  ASSERT_EQ(sessions.size(), 3u);
  EXPECT_TRUE(sessions[2].refused);
  EXPECT_EQ(sessions[2].reason, "too few poses");
  EXPECT_FALSE(sessions[2].calibration);
  EXPECT_EQ(store.sessions().size(), 4u);
  EXPECT_NE(input_error([&] { (void)store.session(99); }).find("no session 99"), std::string::npos);
}

TEST(Store, NotAStoreIsRefusedNamingTheFile) {
  test::TempDir dir;
  const std::string text = dir.write("notes.db", "this is a text file, not a database\n");
  for (auto access : {Store::Access::kRead, Store::Access::kReadWrite}) {
    const std::string m = input_error([&] { Store s(text, access); });
    EXPECT_EQ(m.rfind(text + ": ", 0), 0u) << m;
    EXPECT_NE(m.find("not a plumb calibration store"), std::string::npos) << m;
  }
  EXPECT_EQ(test::slurp(text), "this is a text file, not a database\n");  // untouched
  const std::string absent = dir.path("absent.db");
  EXPECT_NE(
      input_error([&] { Store s(absent, Store::Access::kRead); }).find("no such calibration store"),
      std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(absent));
  const std::string other = dir.path("other.db");
  exec(other, "CREATE TABLE messages (id INTEGER)");
  EXPECT_NE(input_error([&] { Store s(other, Store::Access::kReadWrite); }).find("another program"),
            std::string::npos);
}

TEST(Store, ATruncatedStoreIsRefused) {
  test::TempDir dir;
  const std::string path = dir.path("cal.db");
  {
    Store store(path, Store::Access::kReadWrite);
    for (int i = 0; i < 40; ++i) store.add(calibration(0.001 * i), {}, recording("imu-1", i));
    store.add(calibration(0.1), parameter_groups(calibration(0.1)), recording("imu-1", 50));
  }
  exec(path, "PRAGMA wal_checkpoint(TRUNCATE)");
  const auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 8192u);
  std::filesystem::resize_file(path, size / 2);
  const std::string m = input_error([&] {
    const Store store(path, Store::Access::kRead);
    (void)store.sessions();
  });
  EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
  EXPECT_EQ(std::filesystem::file_size(path), size / 2);
}

TEST(Store, ANewerSchemaIsRefusedInOneLine) {
  test::TempDir dir;
  const std::string path = dir.path("cal.db");
  { Store store(path, Store::Access::kReadWrite); }
  exec(path, "PRAGMA user_version=" + std::to_string(kSchemaVersion + 1));
  for (auto access : {Store::Access::kRead, Store::Access::kReadWrite}) {
    const std::string m = input_error([&] { Store s(path, access); });
    EXPECT_EQ(m, path +
                     ": a calibration store of schema version 2, newer than this plumb's (1): "
                     "read it with a newer plumb");
  }
}

TEST(Store, AStoreOfThisVersionIsReadAfterAnAddedColumn) {
  // A later schema that only adds a column is still this version's to read: what this plumb
  // wrote comes back the same.
  test::TempDir dir;
  const std::string path = dir.path("cal.db");
  {
    Store store(path, Store::Access::kReadWrite);
    store.add(calibration(0.001), parameter_groups(calibration(0.001)), recording("imu-1", 1));
  }
  exec(path, "ALTER TABLE sessions ADD COLUMN operator TEXT");
  const Store store(path, Store::Access::kRead);
  ASSERT_EQ(store.sessions().size(), 1u);
  EXPECT_EQ(io::to_yaml(*store.sessions()[0].calibration), io::to_yaml(calibration(0.001)));
}

TEST(Store, AReadOnlyStoreIsRefusedForAddingAndKeptAsItWas) {
  test::TempDir dir;
  const std::string path = dir.path("cal.db");
  {
    Store store(path, Store::Access::kReadWrite);
    store.add(calibration(0.001), {}, recording("imu-1", 1));
  }
  exec(path, "PRAGMA wal_checkpoint(TRUNCATE)");
  const std::string before = test::slurp(path);
  ::chmod(path.c_str(), 0444);
  const std::string m = input_error([&] { Store s(path, Store::Access::kReadWrite); });
  EXPECT_EQ(m, path + ": the store is read-only: a session cannot be added");
  EXPECT_EQ(test::slurp(path), before);
  const Store readable(path, Store::Access::kRead);  // reading it is fine
  EXPECT_EQ(readable.sessions().size(), 1u);
}

TEST(Store, AnEmptyStoreSaysSo) {
  test::TempDir dir;
  const std::string path = dir.write("empty.db", "");
  EXPECT_NE(input_error([&] { Store s(path, Store::Access::kRead); }).find("an empty file"),
            std::string::npos);
  Store created(path, Store::Access::kReadWrite);  // an empty file becomes a store
  EXPECT_TRUE(created.sessions().empty());
}

TEST(Parameters, AnUnalignedMagnetometerMatrixIsItsUpperTriangle) {
  models::ImuCalibration c;
  models::MagBlock m;
  m.model.matrix << 1.0, 0.1, 0.2, 0.1, 1.1, 0.3, 0.2, 0.3, 0.9;  // symmetric: unaligned
  m.sigma = models::MagSigma{};
  m.sigma->offset << 1, 2, 3;
  m.sigma->matrix.setConstant(1e-3);
  c.magnetometer = m;
  auto groups = parameter_groups(c);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[1].names,
            (std::vector<std::string>{"a_xx", "a_xy", "a_xz", "a_yy", "a_yz", "a_zz"}));
  EXPECT_EQ(groups[1].value, (Eigen::VectorXd(6) << 1.0, 0.1, 0.2, 1.1, 0.3, 0.9).finished());
  c.magnetometer->dip_deg = 60;  // aligned: the nine entries
  groups = parameter_groups(c);
  EXPECT_EQ(groups[1].names.size(), 9u);
}

std::string squeezed(const std::string& s) {
  return std::regex_replace(s, std::regex("\\s+"), " ");
}

TEST(Store, TheSchemaIsTheOneTheDocsShow) {
  test::TempDir dir;
  const Store store(dir.path("cal.db"), Store::Access::kReadWrite);
  const std::string doc = test::slurp(std::string(PLUMB_SOURCE_DIR) + "/docs/history.md");
  const std::string open = "<!-- schema -->\n```sql\n";
  const auto begin = doc.find(open);
  ASSERT_NE(begin, std::string::npos) << "docs/history.md has no schema block";
  const auto end = doc.find("```", begin + open.size());
  EXPECT_EQ(squeezed(doc.substr(begin + open.size(), end - begin - open.size())),
            squeezed(store.schema()));
}

}  // namespace
}  // namespace plumb::history
