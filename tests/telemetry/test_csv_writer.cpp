// Tests of telemetry/csv_writer: header, numbers, empty NaN cells, quoting, errors.
#include "telemetry/csv_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace {

// Tests the exact text of a small file.
TEST(CsvWriter, WritesExactText) {
  const std::string path = ::testing::TempDir() + "/georover_writer.csv";
  {
    telemetry::CsvWriter w(path, {"t_s", "note"});
    const double row[2] = {0.5, NAN};
    w.row(row, 2);
    w.row_text({"1", "a, \"b\""});
    w.close();
  }
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), "t_s,note\n0.5,\n1,\"a, \"\"b\"\"\"\n");
}

// Tests that a wrong row width and an unwritable path throw.
TEST(CsvWriter, ErrorsThrow) {
  EXPECT_THROW(telemetry::CsvWriter("/proc/nope/x.csv", {"a"}), std::runtime_error);
  telemetry::CsvWriter w(::testing::TempDir() + "/georover_writer2.csv", {"a", "b"});
  const double one[1] = {1};
  EXPECT_THROW(w.row(one, 1), std::runtime_error);
}

}  // namespace
