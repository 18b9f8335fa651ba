// Tests of telemetry/sqlite_log: tables and rows read back through SQLite itself.
#include "telemetry/sqlite_log.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>

namespace {

double query_double(const std::string& path, const std::string& sql, int flags = SQLITE_OPEN_READONLY) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, flags, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  double v = NAN;
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL) v = sqlite3_column_double(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

// Tests that rows written (across several transactions) read back, with NaN as NULL.
TEST(SqliteLog, RowsReadBack) {
  const std::string path = ::testing::TempDir() + "/georover_log_test.sqlite";
  {
    telemetry::SqliteLog log(path);
    const int t = log.create_table("samples", {{"t_s", "REAL"}, {"x_m", "REAL"}});
    for (int k = 0; k < 5000; ++k) {
      const double v[2] = {k * 0.01, k == 7 ? NAN : 2.0 * k};
      log.insert(t, v, 2);
    }
    const int e = log.create_table("events", {{"t_s", "REAL"}, {"kind", "TEXT"}});
    log.insert_mixed(e, {1.5, 0}, {nullptr, "collision"});
    log.close();
  }
  EXPECT_EQ(query_double(path, "SELECT COUNT(*) FROM samples"), 5000);
  EXPECT_DOUBLE_EQ(query_double(path, "SELECT SUM(x_m) FROM samples"), 2.0 * (4999.0 * 5000 / 2) - 14.0);
  EXPECT_EQ(query_double(path, "SELECT COUNT(*) FROM samples WHERE x_m IS NULL"), 1);
  EXPECT_EQ(query_double(path, "SELECT t_s FROM events WHERE kind = 'collision'"), 1.5);
}

// Tests that misuse and unwritable paths throw instead of corrupting.
TEST(SqliteLog, ErrorsThrow) {
  EXPECT_THROW(telemetry::SqliteLog("/proc/no/such/dir/x.sqlite"), std::runtime_error);
  telemetry::SqliteLog log(::testing::TempDir() + "/georover_log_err.sqlite");
  const int t = log.create_table("a", {{"x", "REAL"}});
  const double v[2] = {1, 2};
  EXPECT_THROW(log.insert(t, v, 2), std::runtime_error);
  EXPECT_THROW(log.create_table("a", {{"x", "REAL"}}), std::runtime_error);  // duplicate table
}

std::string query_text(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::string v;
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0)) v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

// Tests that committed rows are visible to another reader while the log is still being written (WAL),
// and that close() leaves one ordinary file (journal_mode delete, no -wal beside it).
TEST(SqliteLog, CommitIsVisibleWhileWriting) {
  const std::string path = ::testing::TempDir() + "/georover_log_commit.sqlite";
  telemetry::SqliteLog log(path);
  const int t = log.create_table("samples", {{"t_s", "REAL"}});
  for (int k = 0; k < 10; ++k) {
    const double v = k;
    log.insert(t, &v, 1);
  }
  log.commit();
  const double more = 99;
  log.insert(t, &more, 1);  // not committed yet
  EXPECT_EQ(query_text(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(query_double(path, "SELECT COUNT(*) FROM samples"), 10);
  log.close();
  EXPECT_EQ(query_double(path, "SELECT COUNT(*) FROM samples"), 11);
  EXPECT_EQ(query_text(path, "PRAGMA journal_mode"), "delete");
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
}

// Tests that a writer killed (SIGKILL) in the middle of a transaction leaves a database that passes
// integrity_check and holds exactly the committed rows.
TEST(SqliteLog, KilledWriterKeepsCommittedRows) {
  const std::string path = ::testing::TempDir() + "/georover_log_killed.sqlite";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    telemetry::SqliteLog log(path);
    const int t = log.create_table("samples", {{"t_s", "REAL"}, {"x_m", "REAL"}, {"y_m", "REAL"}});
    for (int k = 0; k < 30000; ++k) {  // 30000 committed rows: several pages of the WAL
      const double v[3] = {k * 0.02, 1.0 * k, -1.0 * k};
      log.insert(t, v, 3);
      if (k % 50 == 49) log.commit();
    }
    for (int k = 0; k < 1500; ++k) {  // and an open transaction of 1500 more (under the 2000-row cap)
      const double v[3] = {1e6, 0, 0};
      log.insert(t, v, 3);
    }
    raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(query_text(path, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(query_double(path, "SELECT COUNT(*) FROM samples", SQLITE_OPEN_READWRITE), 30000);
  EXPECT_EQ(query_double(path, "SELECT MAX(t_s) FROM samples", SQLITE_OPEN_READWRITE), 29999 * 0.02);
}

// A viewer (a user's sqlite3 shell, a dashboard, a test polling the file) reads the log while the run writes
// it: it opens the file as soon as it exists and reads in short transactions, again and again. The run must
// neither fail (switching to WAL at the start needs the file alone for a moment: the log waits for the
// reader's lock instead of giving up) nor end with rows only in the -wal file (a user who copies the
// .sqlite alone would lose them: close() checkpoints the WAL into the file, waiting for readers).
// Measured on this test: without sqlite3_busy_timeout 35 of the 60 constructions failed with "database is
// locked"; without the TRUNCATE checkpoint 54 of the 60 copied files lacked rows.
TEST(SqliteLog, AViewerReadingDuringTheRunNeitherFailsItNorKeepsRowsInTheWal) {
  const std::string path = ::testing::TempDir() + "/georover_log_viewer.sqlite";
  const std::string copy = ::testing::TempDir() + "/georover_log_viewer_copy.sqlite";
  int failed = 0, incomplete = 0;
  const int runs = 60, rows = 200;
  for (int run = 0; run < runs; ++run) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
    std::atomic<bool> stop{false};
    std::thread viewer([&] {
      while (!stop && !std::filesystem::exists(path)) std::this_thread::yield();
      while (!stop) {
        sqlite3* db = nullptr;
        if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
          sqlite3_exec(db, "BEGIN; SELECT COUNT(*) FROM sqlite_master;", nullptr, nullptr, nullptr);
          std::this_thread::sleep_for(std::chrono::microseconds(200));
          sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
        }
        sqlite3_close(db);
      }
    });
    try {
      telemetry::SqliteLog log(path);
      const int t = log.create_table("samples", {{"t_s", "REAL"}});
      for (int k = 0; k < rows; ++k) {
        const double v = k;
        log.insert(t, &v, 1);
      }
      log.close();
    } catch (const std::exception& e) {
      ++failed;
      ADD_FAILURE() << "run " << run << ": " << e.what();
    }
    stop = true;
    viewer.join();
    // The .sqlite alone, as a user copies it.
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(copy + suffix);
    std::filesystem::copy_file(path, copy);
    if (query_double(copy, "SELECT COUNT(*) FROM samples") != rows) ++incomplete;
  }
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(incomplete, 0) << "of " << runs << " copies of the .sqlite alone lacked rows";
}

}  // namespace
