#include "telemetry/sqlite_log.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace telemetry {
namespace {
constexpr size_t kRowsPerTransaction = 2000;
std::string quoted(const std::string& name) {
  std::string q = "\"";
  for (char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

SqliteLog::SqliteLog(const std::string& path) : path_(path) {
  std::remove(path.c_str());
  // A stale WAL from a killed earlier run would be replayed into the new file.
  std::remove((path + "-wal").c_str());
  std::remove((path + "-shm").c_str());
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": cannot create SQLite log: " + msg);
  }
  // A reader (the user's viewer, a test polling the file) may hold a lock at the moment the log needs one —
  // switching the journal mode at the start and at close() needs the file alone: wait for it, up to 5 s,
  // rather than fail the run.
  sqlite3_busy_timeout(db_, 5000);
  // WAL: a commit appends to the -wal file, and a reader (or the next open after a kill) sees exactly
  // the committed transactions. NORMAL syncs only at checkpoints; a killed process loses nothing that
  // was committed (the OS has it), only a power cut can lose the last transactions.
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec("BEGIN");
}

SqliteLog::~SqliteLog() {
  try {
    close();
  } catch (...) {
  }
}

void SqliteLog::fail(const std::string& what) const {
  throw std::runtime_error(path_ + ": " + what + ": " + (db_ ? sqlite3_errmsg(db_) : "closed"));
}

void SqliteLog::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "?";
    sqlite3_free(err);
    throw std::runtime_error(path_ + ": " + msg + " in: " + sql.substr(0, 80));
  }
}

int SqliteLog::create_table(const std::string& name, const std::vector<Column>& columns) {
  if (!db_) fail("create_table after close");
  std::string sql = "CREATE TABLE " + quoted(name) + " (";
  std::string ins = "INSERT INTO " + quoted(name) + " VALUES (";
  for (size_t i = 0; i < columns.size(); ++i) {
    sql += (i ? ", " : "") + quoted(columns[i].name) + " " + columns[i].type;
    ins += i ? ",?" : "?";
  }
  exec(sql + ")");
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, (ins + ")").c_str(), -1, &st, nullptr) != SQLITE_OK) fail("prepare insert into " + name);
  tables_.push_back({name, columns.size(), st});
  return static_cast<int>(tables_.size() - 1);
}

void SqliteLog::commit() {
  if (!db_) fail("commit after close");
  exec("COMMIT");
  exec("BEGIN");
  pending_ = 0;
  ++commits_;
}

void SqliteLog::row_done() {
  if (++pending_ >= kRowsPerTransaction) commit();
}

void SqliteLog::insert(int table, const double* values, size_t count) {
  Table& t = tables_.at(static_cast<size_t>(table));
  if (count != t.columns) throw std::runtime_error(path_ + ": " + t.name + ": wrong number of values");
  for (size_t i = 0; i < count; ++i) {
    const int col = static_cast<int>(i + 1);
    if (std::isfinite(values[i])) sqlite3_bind_double(t.insert, col, values[i]);
    else sqlite3_bind_null(t.insert, col);
  }
  if (sqlite3_step(t.insert) != SQLITE_DONE) fail("insert into " + t.name);
  sqlite3_reset(t.insert);
  row_done();
}

void SqliteLog::insert_text(int table, const std::vector<std::string>& values) {
  Table& t = tables_.at(static_cast<size_t>(table));
  if (values.size() != t.columns) throw std::runtime_error(path_ + ": " + t.name + ": wrong number of values");
  for (size_t i = 0; i < values.size(); ++i)
    sqlite3_bind_text(t.insert, static_cast<int>(i + 1), values[i].c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(t.insert) != SQLITE_DONE) fail("insert into " + t.name);
  sqlite3_reset(t.insert);
  row_done();
}

void SqliteLog::insert_mixed(int table, const std::vector<double>& numbers, const std::vector<const char*>& text) {
  Table& t = tables_.at(static_cast<size_t>(table));
  if (numbers.size() != t.columns || text.size() != t.columns)
    throw std::runtime_error(path_ + ": " + t.name + ": wrong number of values");
  for (size_t i = 0; i < t.columns; ++i) {
    const int col = static_cast<int>(i + 1);
    if (text[i]) sqlite3_bind_text(t.insert, col, text[i], -1, SQLITE_TRANSIENT);
    else if (std::isfinite(numbers[i])) sqlite3_bind_double(t.insert, col, numbers[i]);
    else sqlite3_bind_null(t.insert, col);
  }
  if (sqlite3_step(t.insert) != SQLITE_DONE) fail("insert into " + t.name);
  sqlite3_reset(t.insert);
  row_done();
}

void SqliteLog::close() {
  if (!db_) return;
  for (Table& t : tables_) sqlite3_finalize(t.insert);
  tables_.clear();
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, "COMMIT", nullptr, nullptr, &err);
  sqlite3_free(err);
  if (rc == SQLITE_OK) ++commits_;
  // Every committed row into the .sqlite itself, so that the file alone (as a user copies it) is the whole
  // log: TRUNCATE waits (busy timeout) for a viewer's read transaction to end. Then back to a rollback
  // journal, which removes the -wal; that needs the file alone and fails while a viewer still has it open,
  // harmlessly: the WAL is empty by then. A failure of both leaves a valid WAL database.
  sqlite3_exec(db_, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr);
  sqlite3_exec(db_, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
  sqlite3_close(db_);
  db_ = nullptr;
  if (rc != SQLITE_OK) throw std::runtime_error(path_ + ": final commit failed");
}

}  // namespace telemetry
