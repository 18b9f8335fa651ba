#include "telemetry/sqlite_reader.h"

#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace telemetry {

double SqliteCell::real() const { return type == Type::kNumber ? number : NAN; }

int SqliteRows::column(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return int(i);
  return -1;
}

SqliteReader::SqliteReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such file");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string m = db_ ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": " + m);
  }
  // A file that is not a database fails at the first read, not at the open.
  try {
    query("SELECT count(*) FROM sqlite_master");
  } catch (const std::runtime_error&) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": not an SQLite database");
  }
}

SqliteReader::~SqliteReader() {
  if (db_) sqlite3_close(db_);
}

bool SqliteReader::has_table(const std::string& name) const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?", -1, &st, nullptr) != SQLITE_OK)
    return false;
  sqlite3_bind_text(st, 1, name.c_str(), -1, SQLITE_TRANSIENT);
  const bool found = sqlite3_step(st) == SQLITE_ROW;
  sqlite3_finalize(st);
  return found;
}

SqliteRows SqliteReader::query(const std::string& sql) const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
    throw std::runtime_error(path_ + ": " + sqlite3_errmsg(db_));
  SqliteRows out;
  const int n = sqlite3_column_count(st);
  for (int i = 0; i < n; ++i) out.columns.emplace_back(sqlite3_column_name(st, i));
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    std::vector<SqliteCell> row(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      SqliteCell& c = row[static_cast<size_t>(i)];
      switch (sqlite3_column_type(st, i)) {
        case SQLITE_INTEGER:
        case SQLITE_FLOAT:
          c.type = SqliteCell::Type::kNumber;
          c.number = sqlite3_column_double(st, i);
          break;
        case SQLITE_TEXT:
        case SQLITE_BLOB: {
          c.type = SqliteCell::Type::kText;
          const void* p = sqlite3_column_blob(st, i);
          c.text.assign(static_cast<const char*>(p ? p : ""), static_cast<size_t>(sqlite3_column_bytes(st, i)));
          break;
        }
        default: break;
      }
    }
    out.rows.push_back(std::move(row));
  }
  const std::string err = rc == SQLITE_DONE ? "" : sqlite3_errmsg(db_);
  sqlite3_finalize(st);
  if (!err.empty()) throw std::runtime_error(path_ + ": " + err);
  return out;
}

}  // namespace telemetry
