#pragma once
// The store's schema, version history::kSchemaVersion: the statements docs/history.md shows
// (a test compares them with what a new store's sqlite_master holds).

namespace plumb::history {

/// "PLMB": tells a plumb store from another program's SQLite database.
inline constexpr int kApplicationId = 0x504C4D42;

inline constexpr const char* kSchemaSql[] = {
    R"(CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  device TEXT NOT NULL,
  recorded_unix_s REAL NOT NULL,
  time_source TEXT NOT NULL,
  added_unix_s REAL NOT NULL,
  log_name TEXT NOT NULL,
  log_sha256 TEXT NOT NULL,
  temp_min_c REAL,
  temp_max_c REAL,
  status TEXT NOT NULL CHECK (status IN ('ok', 'refused')),
  reason TEXT NOT NULL,
  plumb_version TEXT NOT NULL,
  calibration_yaml TEXT,
  accel_rmse_after REAL,
  gyro_rms_after_deg REAL,
  mag_rmse_after_percent REAL
))",
    R"(CREATE INDEX sessions_by_device_time ON sessions (device, recorded_unix_s))",
    R"(CREATE TABLE parameters (
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  grp TEXT NOT NULL,
  k INTEGER NOT NULL,
  name TEXT NOT NULL,
  unit TEXT NOT NULL,
  value REAL NOT NULL,
  sigma REAL NOT NULL,
  PRIMARY KEY (session_id, grp, k)
))",
    R"(CREATE TABLE covariances (
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  grp TEXT NOT NULL,
  i INTEGER NOT NULL,
  j INTEGER NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (session_id, grp, i, j)
))",
};

}  // namespace plumb::history
