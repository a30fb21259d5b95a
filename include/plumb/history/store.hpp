#pragma once
/// @file
/// The calibration store: every calibration of every device kept in one SQLite file, one
/// session a row, with the calibration file's text, its parameters and their covariances
/// (parameters.hpp), the recording it came from and the plumb that made it. The schema is
/// docs/history.md's; its version is the file's `PRAGMA user_version`, and a store from a
/// newer plumb is refused.
///
///     history::Store store("cal.db", history::Store::Access::kReadWrite);
///     store.add(calib::calibrate(log), history::recording_of(log, {"session.csv"}, "imu-7"));
///     auto c = store.for_time("imu-7", t_unix_s);   // the calibration for a later recording
///
/// Writers take SQLite's own locks (write-ahead log, a busy timeout), one transaction per
/// session, so two processes adding at once each add theirs whole and the file stays sound;
/// a session that fails to be written leaves nothing behind.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/pipeline.hpp"
#include "plumb/history/parameters.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::history {

/// The schema version this plumb writes and reads (the store's PRAGMA user_version).
inline constexpr int kSchemaVersion = 1;

/// What is known of the recording a session calibrated.
struct Recording {
  std::string device;        ///< the unit's identifier, as the user names it
  std::string log_name;      ///< the log's file name(s), as given
  std::string log_sha256;    ///< SHA-256 of the log's bytes (hex), empty when not read
  double recorded_unix_s{};  ///< when it was recorded [s since 1970-01-01 UTC]
  /// Where recorded_unix_s came from: "log clock" (timestamps that are Unix times), "file
  /// modified" (the file's modification time), "read" (a stream: when it was read) or
  /// "given".
  std::string time_source = "given";
  std::optional<double> temp_min_c;  ///< the log's temperature range [degC], when it has one
  std::optional<double> temp_max_c;
};

/// The recording of `log`, read from `files` (hashed; the first's modification time is the
/// recording's time unless the log's own timestamps are Unix times; "-", standard input, is
/// neither hashed nor dated), for `device`. Throws InputError when a file cannot be read.
Recording recording_of(const io::ImuLog& log, const std::vector<std::string>& files,
                       const std::string& device);

/// The log's time as it names itself: its first timestamp when the timestamps are Unix times
/// (between 2000 and 2100, not made from a rate), else the first file's modification time,
/// else (no file: a stream) now; `source` says which ("log clock", "file modified", "read").
double recording_time(const io::ImuLog& log, const std::vector<std::string>& files,
                      std::string* source);

/// One session as the store holds it.
struct Session {
  std::int64_t id = 0;  ///< the store's session number, increasing in the order of adding
  Recording recording;
  double added_unix_s = 0;  ///< when it was added [s since 1970-01-01 UTC]
  bool refused = false;     ///< kept as refused: no calibration, `reason` says why
  std::string reason;
  std::string plumb_version;  ///< of the plumb that calibrated it
  /// The calibration (from its stored file text); empty when refused.
  std::optional<models::ImuCalibration> calibration;
  std::vector<ParameterGroup> groups;  ///< parameters.hpp's, with their covariances

  /// The group called `name`, nullptr if the session has none.
  [[nodiscard]] const ParameterGroup* group(const std::string& name) const;
};

/// A calibration store on disk.
class Store {
 public:
  enum class Access {
    kRead,       ///< an existing store, never modified
    kReadWrite,  ///< created when absent; refused when the file cannot be written
  };

  /// Opens (or with kReadWrite creates) the store at `path`. Throws InputError naming the
  /// file when it is absent (kRead), not a plumb store (a text file, a truncated database,
  /// another program's database), from a newer plumb, or read-only for kReadWrite.
  Store(const std::string& path, Access access);
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;

  [[nodiscard]] const std::string& path() const;

  /// Adds the calibration `result` of `recording` in one transaction; returns its id.
  std::int64_t add(const calib::CalibrationResult& result, const Recording& recording);
  /// Adds a calibration with its parameter groups as given (a calibration read from a file,
  /// or groups a test has made); returns its id.
  std::int64_t add(const models::ImuCalibration& calibration,
                   const std::vector<ParameterGroup>& groups, const Recording& recording);
  /// Keeps a calibration that was refused, with its reason; returns its id.
  std::int64_t add_refused(const Recording& recording, const std::string& reason);

  /// The devices, sorted.
  [[nodiscard]] std::vector<std::string> devices() const;
  /// The sessions of `device` (every device's when empty) by recording time, then id.
  [[nodiscard]] std::vector<Session> sessions(const std::string& device = {}) const;
  /// Session `id`; throws InputError when there is none.
  [[nodiscard]] Session session(std::int64_t id) const;
  /// The latest calibrated (not refused) session of `device` recorded at or before
  /// `unix_s`; none when every session is later.
  [[nodiscard]] std::optional<Session> for_time(const std::string& device, double unix_s) const;
  /// The schema's SQL as sqlite_master holds it, one statement a line ending in ';' (what
  /// `sqlite3 cal.db .schema` prints).
  [[nodiscard]] std::string schema() const;
  /// SQLite's `PRAGMA integrity_check`: "ok", or what it found.
  [[nodiscard]] std::string integrity_check() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace plumb::history

namespace plumb::history {

/// The session whose calibration applies to a recording of `device` made at `unix_s`: the
/// latest calibrated one recorded at or before it, or session `id` when given (which must be
/// a calibrated session of `device`). Throws InputError naming the store when there is none.
/// "2026-03-01 14:05:09" (UTC) of a Unix time [s].
std::string utc_text(double unix_s);

Session calibration_for(const Store& store, const std::string& device, double unix_s,
                        std::optional<std::int64_t> id = std::nullopt);

/// The time of the log at `path` (recording_time of the log read with `read`).
double log_time(const std::string& path, const io::ReadOptions& read, std::string* source);

}  // namespace plumb::history
