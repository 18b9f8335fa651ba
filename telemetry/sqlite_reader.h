#pragma once
/// \file sqlite_reader.h
/// telemetry::SqliteReader — reads back a run's log.sqlite (opened read-only, never changed): which tables it
/// has and the rows of a query, each cell as SQLite gave it (NULL, a number or text). For `georover replay`.
#include <cstdint>
#include <string>
#include <vector>

struct sqlite3;

namespace telemetry {

struct SqliteCell {
  enum class Type : uint8_t { kNull, kNumber, kText } type = Type::kNull;
  double number = 0;  ///< kNumber (INTEGER or REAL)
  std::string text;   ///< kText (and BLOB bytes)
  /// The number, NaN for NULL or text.
  double real() const;
};

struct SqliteRows {
  std::vector<std::string> columns;
  std::vector<std::vector<SqliteCell>> rows;
  /// Index of a column by name, −1 when absent.
  int column(const std::string& name) const;
};

class SqliteReader {
 public:
  /// Throws std::runtime_error "PATH: …" when the file is missing or not an SQLite database.
  explicit SqliteReader(const std::string& path);
  ~SqliteReader();
  SqliteReader(const SqliteReader&) = delete;
  SqliteReader& operator=(const SqliteReader&) = delete;

  bool has_table(const std::string& name) const;
  /// Runs one statement; throws std::runtime_error with SQLite's message when it fails.
  SqliteRows query(const std::string& sql) const;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace telemetry
