#pragma once
// A thin owner of an SQLite connection and its statements for the calibration store: every
// failure becomes an InputError naming the store's file and what SQLite said.

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace plumb::history {

class Db {
 public:
  /// Opens `path` with SQLite's `flags`; throws InputError (`path: what`) on failure.
  Db(const std::string& path, int flags);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  [[nodiscard]] sqlite3* get() const { return db_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Runs `sql` (statements without results); throws InputError with `what` on failure.
  void exec(const std::string& sql, std::string_view what) const;
  /// `path: what (SQLite: its message)`.
  [[noreturn]] void fail(std::string_view what) const;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

/// One prepared statement; bind by 1-based index, step, read columns.
class Stmt {
 public:
  Stmt(const Db& db, const std::string& sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(int i, std::string_view text);
  Stmt& bind(int i, double v);
  Stmt& bind(int i, std::int64_t v);
  Stmt& bind(int i, const std::optional<double>& v);  ///< NULL when empty
  /// True while there is a row; false at the end. Throws InputError on failure.
  bool step(std::string_view what);
  /// Runs a statement without results (step, then reset for its next binding).
  void run(std::string_view what);

  [[nodiscard]] std::string text(int col) const;
  [[nodiscard]] double real(int col) const { return sqlite3_column_double(s_, col); }
  [[nodiscard]] std::int64_t integer(int col) const { return sqlite3_column_int64(s_, col); }
  [[nodiscard]] std::optional<double> maybe_real(int col) const;

 private:
  const Db& db_;
  sqlite3_stmt* s_ = nullptr;
};

}  // namespace plumb::history
