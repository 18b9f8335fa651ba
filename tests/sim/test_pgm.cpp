// Tests of sim/pgm: P2/P5, 8/16-bit parsing against hand-written rasters, and clear errors for malformed
// files.
#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "sim/world/pgm.h"

namespace {

const std::string kData = std::string(GEOROVER_SOURCE_DIR) + "/tests/data/";

// Expects parse_pgm(bytes) to throw a runtime_error whose message starts with "name: " and contains `what`.
void expect_error(const std::string& bytes, const std::string& what) {
  try {
    sim::parse_pgm(bytes, "img.pgm");
    ADD_FAILURE() << "no error for: " << bytes.substr(0, 40);
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("img.pgm: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << "message: " << msg << "\nexpected to contain: " << what;
  }
}

// The raster of tests/data/tilted_plane_*: grey 20 + 10·j + 30·i with i counted from the bottom row.
int plane_grey(int row, int col) { return 20 + 10 * col + 30 * (2 - row); }

// Tests that an ASCII 8-bit file with a comment is read pixel by pixel.
TEST(Pgm, ReadsAsciiEightBit) {
  const sim::PgmImage img = sim::read_pgm(kData + "tilted_plane_p2_8bit.pgm");
  ASSERT_EQ(img.width, 4);
  ASSERT_EQ(img.height, 3);
  EXPECT_EQ(img.maxval, 255);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(img.at(r, c), plane_grey(r, c)) << r << "," << c;
  EXPECT_DOUBLE_EQ(img.normalized(0, 3), 110.0 / 255.0);
}

// Tests that binary 8-bit and 16-bit (big-endian) files give the same raster as the ASCII one.
TEST(Pgm, ReadsBinaryEightAndSixteenBit) {
  const sim::PgmImage b8 = sim::read_pgm(kData + "tilted_plane_p5_8bit.pgm");
  const sim::PgmImage b16 = sim::read_pgm(kData + "tilted_plane_p5_16bit.pgm");
  ASSERT_EQ(b8.width, 4);
  ASSERT_EQ(b16.height, 3);
  EXPECT_EQ(b16.maxval, 2000);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(b8.at(r, c), plane_grey(r, c));
      EXPECT_EQ(b16.at(r, c), 10 * plane_grey(r, c));
    }
  }
  // 0x0320 = 800 is the first 16-bit sample (row 0, col 0): 10·(20 + 60).
  EXPECT_EQ(b16.at(0, 0), 0x0320);
}

// Tests that a 16-bit sample uses the most significant byte first and that maxval 255/256 switch width.
TEST(Pgm, SampleWidthFollowsMaxval) {
  const std::string one_byte = std::string("P5 2 1 255\n") + char(0x01) + char(0xFF);
  const sim::PgmImage a = sim::parse_pgm(one_byte, "a");
  EXPECT_EQ(a.at(0, 0), 1);
  EXPECT_EQ(a.at(0, 1), 255);
  const std::string two_bytes = std::string("P5 1 1 256\n") + char(0x01) + char(0x00);
  EXPECT_EQ(sim::parse_pgm(two_bytes, "b").at(0, 0), 256);
  const std::string max16 = std::string("P5 1 1 65535\n") + char(0xFF) + char(0xFF);
  EXPECT_EQ(sim::parse_pgm(max16, "c").at(0, 0), 65535);
}

// Tests that comments may appear between header fields and that any whitespace separates them.
TEST(Pgm, AcceptsCommentsAndWhitespaceInHeader) {
  const sim::PgmImage img = sim::parse_pgm("P2#c0\n# c1\n 2\t#c2\n1\r\n# c3\n9\n3 9", "x");
  EXPECT_EQ(img.width, 2);
  EXPECT_EQ(img.height, 1);
  EXPECT_EQ(img.maxval, 9);
  EXPECT_EQ(img.at(0, 0), 3);
  EXPECT_EQ(img.at(0, 1), 9);
}

// Tests that encode_pgm and parse_pgm round-trip in both formats and both sample widths.
TEST(Pgm, EncodeParseRoundTrip) {
  for (int maxval : {7, 255, 4095}) {
    sim::PgmImage img;
    img.width = 3;
    img.height = 2;
    img.maxval = maxval;
    img.pixels = {0, 1, 2, static_cast<uint16_t>(maxval), static_cast<uint16_t>(maxval / 2), 3};
    for (bool binary : {false, true}) {
      const sim::PgmImage back = sim::parse_pgm(sim::encode_pgm(img, binary), "rt");
      EXPECT_EQ(back.width, 3);
      EXPECT_EQ(back.height, 2);
      EXPECT_EQ(back.maxval, maxval);
      EXPECT_EQ(back.pixels, img.pixels) << "maxval " << maxval << " binary " << binary;
    }
  }
}

// Tests that a bad magic number is reported as such.
TEST(Pgm, RejectsBadMagic) {
  expect_error("P6\n1 1\n255\n\x01\x02\x03", "bad magic number 'P6'");
  expect_error("P3 1 1 255 0 0 0", "bad magic number 'P3'");
  expect_error("GIF89a", "bad magic number 'GI'");
  expect_error("P", "too short");
  expect_error("", "too short");
  expect_error("P25 1 1 255 0", "bad magic number");
}

// Tests that maxval outside 1..65535 is rejected with its value.
TEST(Pgm, RejectsBadMaxval) {
  expect_error("P2 1 1 0 0", "bad maxval 0");
  expect_error("P2 1 1 65536 0", "bad maxval 65536");
  expect_error("P2 1 1 -5 0", "maxval is not a non-negative decimal number");
  expect_error("P2 1 1 25x5 0", "maxval is followed by 'x'");
}

// Tests that a missing, non-numeric or zero size is rejected.
TEST(Pgm, RejectsBadSize) {
  expect_error("P2 ", "unexpected end of file while reading width");
  expect_error("P2 abc 1 255 0", "width is not a non-negative decimal number");
  expect_error("P2 0 1 255", "is empty");
  expect_error("P2 3 0 255", "is empty");
  expect_error("P5 100000 100000 255\n", "exceeds the limit");
  expect_error("P5 99999999999 1 255\n", "width is too large");
}

// Tests that truncated rasters are reported with expected and found amounts.
TEST(Pgm, RejectsTruncatedRaster) {
  expect_error("P2 2 2 255 1 2 3", "truncated raster: expected 4 samples, found 3");
  expect_error("P5 2 2 255\n\x01\x02", "truncated raster: expected 4 bytes of pixel data, found 2");
  expect_error("P5 2 1 1000\n\x01\x02\x03", "expected 4 bytes of pixel data, found 3");
  expect_error("P5 2 2 255", "truncated: no raster after the header");
  // And from a file, with the path in the message.
  const std::string path = kData + "truncated_p5.pgm";
  try {
    sim::read_pgm(path);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": truncated raster: expected 12 bytes of pixel data, found 5");
  }
}

// Tests that a sample above maxval or a non-numeric ASCII sample is rejected with its position.
TEST(Pgm, RejectsBadSamples) {
  expect_error("P2 2 1 9 3 10", "pixel 1 (row 0, column 1) has value 10 above maxval 9");
  expect_error("P2 2 1 9 3 z", "pixel value is not a non-negative decimal number (found 'z')");
  expect_error(std::string("P5 1 1 300\n") + char(0x01) + char(0x2D), "value 301 above maxval 300");
}

// Tests that a missing file is an error naming the path.
TEST(Pgm, MissingFileNamesThePath) {
  try {
    sim::read_pgm("/nonexistent/dir/map.pgm");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/map.pgm: cannot open file for reading");
  }
}

// Tests that write_pgm writes a file read_pgm reads back.
TEST(Pgm, WriteThenRead) {
  sim::PgmImage img;
  img.width = 2;
  img.height = 2;
  img.maxval = 65535;
  img.pixels = {0, 65535, 258, 1};
  const std::string path = ::testing::TempDir() + "simworld_pgm_roundtrip.pgm";
  sim::write_pgm(path, img, true);
  EXPECT_EQ(sim::read_pgm(path).pixels, img.pixels);
  std::remove(path.c_str());
  img.pixels[0] = 1;
  img.maxval = 0;
  EXPECT_THROW(sim::encode_pgm(img, true), std::invalid_argument);
}

}  // namespace
