#pragma once
/// \file csv_writer.h
/// A streaming CSV file: header once, then rows as they come (numbers with 9 significant digits, NaN
/// as an empty cell, text quoted when it needs to be).
#include <cstdio>
#include <string>
#include <vector>

namespace telemetry {

/// Writes one CSV file. Throws std::runtime_error naming the path if it cannot open or write.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// A row of numbers; must have as many values as the header.
  void row(const double* values, size_t count);
  /// A row of cells already formatted (quoted here if they hold a comma, quote or newline).
  void row_text(const std::vector<std::string>& cells);
  /// Flushes and closes; throws if a write failed.
  void close();

 private:
  std::string path_;
  FILE* f_ = nullptr;
  size_t columns_;
};

}  // namespace telemetry
