#include "plumb/history/store.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "history/schema.hpp"
#include "history/sqlite_db.hpp"
#include "history/store_impl.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/calibration_file.hpp"

namespace plumb::history {
namespace fs = std::filesystem;

namespace {

// Long enough for another writer's whole session (a few milliseconds) many times over.
constexpr int kBusyTimeoutMs = 30000;

double now_unix_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

int pragma_int(const Db& db, const char* pragma) {
  Stmt s(db, std::string("PRAGMA ") + pragma);
  return s.step("not a plumb calibration store") ? static_cast<int>(s.integer(0)) : 0;
}

// Changing the journal mode needs the database to itself for a moment: a second process
// opening at that instant is told "busy" without the busy handler, so it waits and retries.
void use_wal(const Db& db) {
  for (int attempt = 0;; ++attempt) {
    const int rc = sqlite3_exec(db.get(), "PRAGMA journal_mode=WAL", nullptr, nullptr, nullptr);
    if (rc == SQLITE_OK) return;
    if ((rc & 0xff) != SQLITE_BUSY || attempt > 3000) db.fail("cannot use a write-ahead log");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void create_schema(const Db& db) {
  db.exec("BEGIN IMMEDIATE", "cannot lock the store to create it");
  try {
    // Another writer may have created it while this one waited for the lock.
    if (pragma_int(db, "application_id") == 0) {
      for (const char* sql : kSchemaSql) db.exec(sql, "cannot create the store's tables");
      db.exec(fmt::format("PRAGMA application_id={}", kApplicationId), "cannot mark the store");
      db.exec(fmt::format("PRAGMA user_version={}", kSchemaVersion), "cannot mark the store");
    }
    db.exec("COMMIT", "cannot create the store");
  } catch (...) {
    sqlite3_exec(db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

// Refuses what is not a store this plumb reads; creates the tables of a new, empty file.
void check_store(const Db& db, bool writable) {
  const int app = pragma_int(db, "application_id");
  const int version = pragma_int(db, "user_version");
  if (app == 0 && version == 0) {
    // The statement is finished before creating: an open read would make the write lock
    // fail at once (SQLite's deadlock rule) instead of waiting for another writer.
    const bool empty = [&] {
      Stmt tables(db, "SELECT count(*) FROM sqlite_master");
      return tables.step("not a plumb calibration store") && tables.integer(0) == 0;
    }();
    if (!empty)
      throw InputError(fmt::format(
          "{}: not a plumb calibration store (an SQLite database of another program)", db.path()));
    if (!writable)
      throw InputError(fmt::format("{}: an empty file, not a plumb calibration store", db.path()));
    create_schema(db);
    return;
  }
  if (app != kApplicationId)
    throw InputError(fmt::format(
        "{}: not a plumb calibration store (an SQLite database of another program)", db.path()));
  if (version > kSchemaVersion)
    throw InputError(fmt::format(
        "{}: a calibration store of schema version {}, newer than this plumb's ({}): read it "
        "with a newer plumb",
        db.path(), version, kSchemaVersion));
  if (version < 1)
    throw InputError(
        fmt::format("{}: a calibration store of unknown schema version {}", db.path(), version));
}

int open_flags(const std::string& path, Store::Access access) {
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (exists && !fs::is_regular_file(path, ec))
    throw InputError(fmt::format("{}: not a file (a calibration store is one SQLite file)", path));
  if (access == Store::Access::kRead) {
    if (!exists) throw InputError(fmt::format("{}: no such calibration store", path));
    return SQLITE_OPEN_READONLY;
  }
  // The permission bits too: a store marked read-only stays so even for root, whom
  // access() lets write anything.
  const auto perms = exists ? fs::status(path, ec).permissions() : fs::perms::owner_write;
  const bool marked_read_only =
      (perms & (fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write)) ==
      fs::perms::none;
  if (exists && (marked_read_only || ::access(path.c_str(), W_OK) != 0))
    throw InputError(fmt::format("{}: the store is read-only: a session cannot be added", path));
  return SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
}

}  // namespace

Store::Store(const std::string& path, Access access) {
  impl_ = std::make_unique<Impl>(path, open_flags(path, access));
  const Db& db = impl_->db;
  sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);
  const bool writable = access == Access::kReadWrite;
  if (writable && sqlite3_db_readonly(db.get(), "main") == 1)
    throw InputError(fmt::format("{}: the store is read-only: a session cannot be added", path));
  // A file that is not an SQLite database is told as such before the journal is touched.
  (void)pragma_int(db, "schema_version");
  if (writable) use_wal(db);
  check_store(db, writable);
  if (writable) db.exec("PRAGMA foreign_keys=ON", "cannot turn on foreign keys");
}

Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

const std::string& Store::path() const { return impl_->db.path(); }

std::int64_t Store::add(const calib::CalibrationResult& result, const Recording& recording) {
  return add(result.calibration, parameter_groups(result), recording);
}

namespace {

struct Figures {
  std::optional<double> accel_rmse, gyro_rms_deg, mag_rmse_percent;
};

Figures figures_of(const models::ImuCalibration& c) {
  Figures f;
  if (c.accelerometer && c.accelerometer->fit) f.accel_rmse = c.accelerometer->fit->rmse_after;
  if (c.gyroscope && c.gyroscope->fit) f.gyro_rms_deg = c.gyroscope->fit->residual_after_deg;
  if (c.magnetometer && c.magnetometer->fit) f.mag_rmse_percent = c.magnetometer->fit->rmse_after;
  return f;
}

std::int64_t insert_session(const Db& db, const Recording& r, const std::string& status,
                            const std::string& reason, const std::string* yaml, const Figures& f) {
  Stmt s(db,
         "INSERT INTO sessions (device, recorded_unix_s, time_source, added_unix_s, log_name, "
         "log_sha256, temp_min_c, temp_max_c, status, reason, plumb_version, calibration_yaml, "
         "accel_rmse_after, gyro_rms_after_deg, mag_rmse_after_percent) "
         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, r.device).bind(2, r.recorded_unix_s).bind(3, r.time_source).bind(4, now_unix_s());
  s.bind(5, r.log_name).bind(6, r.log_sha256).bind(7, r.temp_min_c).bind(8, r.temp_max_c);
  s.bind(9, status).bind(10, reason).bind(11, std::string_view(PLUMB_VERSION));
  if (yaml) s.bind(12, *yaml);
  s.bind(13, f.accel_rmse).bind(14, f.gyro_rms_deg).bind(15, f.mag_rmse_percent);
  s.run("cannot add the session");
  return sqlite3_last_insert_rowid(db.get());
}

void insert_groups(const Db& db, std::int64_t id, const std::vector<ParameterGroup>& groups) {
  Stmt p(db,
         "INSERT INTO parameters (session_id, grp, k, name, unit, value, sigma) "
         "VALUES (?, ?, ?, ?, ?, ?, ?)");
  Stmt c(db, "INSERT INTO covariances (session_id, grp, i, j, value) VALUES (?, ?, ?, ?, ?)");
  for (const auto& g : groups) {
    const Eigen::VectorXd sigma = g.sigma();
    for (Eigen::Index k = 0; k < g.value.size(); ++k) {
      p.bind(1, id).bind(2, g.name).bind(3, std::int64_t{k}).bind(4, g.names[k]).bind(5, g.unit);
      p.bind(6, g.value[k]).bind(7, sigma[k]).run("cannot add the session's parameters");
    }
    for (Eigen::Index i = 0; i < g.value.size(); ++i)
      for (Eigen::Index j = i; j < g.value.size(); ++j) {
        c.bind(1, id).bind(2, g.name).bind(3, std::int64_t{i}).bind(4, std::int64_t{j});
        c.bind(5, g.covariance(i, j)).run("cannot add the session's covariances");
      }
  }
}

// Runs `body` in one write transaction: all of it is added, or nothing.
template <typename Body>
std::int64_t in_transaction(const Db& db, Body body) {
  db.exec("BEGIN IMMEDIATE", "cannot lock the store to add the session");
  try {
    const std::int64_t id = body();
    db.exec("COMMIT", "cannot add the session");
    return id;
  } catch (...) {
    sqlite3_exec(db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void check_groups(const std::vector<ParameterGroup>& groups) {
  for (const auto& g : groups) {
    const auto n = g.value.size();
    PLUMB_ENSURE(g.covariance.rows() == n && g.covariance.cols() == n &&
                     static_cast<Eigen::Index>(g.names.size()) == n,
                 "a parameter group's names, values and covariance differ in size");
  }
}

}  // namespace

std::int64_t Store::add(const models::ImuCalibration& calibration,
                        const std::vector<ParameterGroup>& groups, const Recording& recording) {
  if (recording.device.empty()) throw InputError(path() + ": a session needs a device name");
  check_groups(groups);
  const std::string yaml = io::to_yaml(calibration);
  const Db& db = impl_->db;
  return in_transaction(db, [&] {
    const std::int64_t id = insert_session(db, recording, "ok", "", &yaml, figures_of(calibration));
    insert_groups(db, id, groups);
    return id;
  });
}

std::int64_t Store::add_refused(const Recording& recording, const std::string& reason) {
  if (recording.device.empty()) throw InputError(path() + ": a session needs a device name");
  const Db& db = impl_->db;
  return in_transaction(
      db, [&] { return insert_session(db, recording, "refused", reason, nullptr, Figures{}); });
}

std::string Store::schema() const {
  Stmt s(impl_->db, "SELECT sql FROM sqlite_master WHERE sql IS NOT NULL ORDER BY rowid");
  std::string out;
  while (s.step("cannot read the schema")) out += s.text(0) + ";\n";
  return out;
}

std::string Store::integrity_check() const {
  Stmt s(impl_->db, "PRAGMA integrity_check");
  std::string out;
  while (s.step("cannot check the store")) out += (out.empty() ? "" : "; ") + s.text(0);
  return out;
}

const ParameterGroup* Session::group(const std::string& name) const {
  for (const auto& g : groups)
    if (g.name == name) return &g;
  return nullptr;
}

}  // namespace plumb::history
