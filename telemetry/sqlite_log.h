#pragma once
/// \file sqlite_log.h
/// A run log in one SQLite file: named tables of typed columns, rows inserted through prepared
/// statements inside batched transactions (so a 1 kHz log does not fsync per row). Schema of the
/// simulator's log: docs/telemetry.md.
#include <sqlite3.h>

#include <memory>
#include <string>
#include <vector>

namespace telemetry {

/// A column: name and SQLite type ("REAL", "INTEGER", "TEXT").
struct Column {
  std::string name;
  std::string type;
};

/// One SQLite database being written. Not thread-safe. Throws std::runtime_error (with the path and
/// SQLite's message) on any failure.
class SqliteLog {
 public:
  /// Creates (or replaces) the file at `path`.
  explicit SqliteLog(const std::string& path);
  ~SqliteLog();
  SqliteLog(const SqliteLog&) = delete;
  SqliteLog& operator=(const SqliteLog&) = delete;

  /// Creates a table; returns its handle for insert().
  int create_table(const std::string& name, const std::vector<Column>& columns);
  /// Inserts a row of numbers (REAL/INTEGER columns; NaN is stored as NULL).
  void insert(int table, const double* values, size_t count);
  /// Inserts a row given as text values (for TEXT columns; a numeric-looking string stays text).
  void insert_text(int table, const std::vector<std::string>& values);
  /// Inserts a row of mixed values: numbers for numeric columns, text where `text[i]` is non-null.
  void insert_mixed(int table, const std::vector<double>& numbers, const std::vector<const char*>& text);
  /// Commits the pending rows and closes the file (also done by the destructor, which does not throw).
  void close();

  const std::string& path() const { return path_; }

 private:
  struct Table {
    std::string name;
    size_t columns;
    sqlite3_stmt* insert;
  };
  void exec(const std::string& sql);
  void row_done();
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<Table> tables_;
  size_t pending_ = 0;
};

}  // namespace telemetry
