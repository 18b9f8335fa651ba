#include "telemetry/csv_writer.h"

#include <cmath>
#include <stdexcept>

namespace telemetry {

namespace {
std::string quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : path_(path), columns_(header.size()) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot open for writing");
  row_text(header);
}

CsvWriter::~CsvWriter() {
  if (f_) std::fclose(f_);
}

void CsvWriter::row(const double* v, size_t n) {
  if (n != columns_) throw std::runtime_error(path_ + ": row has " + std::to_string(n) + " values, header " + std::to_string(columns_));
  for (size_t i = 0; i < n; ++i) {
    if (i) std::fputc(',', f_);
    if (std::isfinite(v[i])) std::fprintf(f_, "%.9g", v[i]);
  }
  std::fputc('\n', f_);
}

void CsvWriter::row_text(const std::vector<std::string>& cells) {
  if (cells.size() != columns_) throw std::runtime_error(path_ + ": row has the wrong number of cells");
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) std::fputc(',', f_);
    std::fputs(quote(cells[i]).c_str(), f_);
  }
  std::fputc('\n', f_);
}

void CsvWriter::close() {
  if (!f_) return;
  const bool bad = std::ferror(f_) != 0;
  const bool closed_bad = std::fclose(f_) != 0;
  f_ = nullptr;
  if (bad || closed_bad) throw std::runtime_error(path_ + ": write failed");
}

}  // namespace telemetry
