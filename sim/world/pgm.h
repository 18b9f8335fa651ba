#pragma once
/// \file pgm.h
/// A reader (and a small writer) for Netpbm grey-level images: P2 (ASCII) and P5 (binary), 8-bit
/// (maxval < 256, one byte per sample) or 16-bit (maxval 256…65535, two bytes per sample, most significant
/// byte first). Used for heightmaps and friction maps. Comments (`#` to the end of the line) are accepted
/// in the header. Only the first image of a multi-image P5 file is read; anything after it is ignored.
#include <cstdint>
#include <string>
#include <vector>

namespace sim {

/// A grey-level image. Row 0 is the top row of the image file; pixels are row-major.
struct PgmImage {
  int width = 0;                 ///< columns (pixels) (-), ≥ 1
  int height = 0;                ///< rows (pixels) (-), ≥ 1
  int maxval = 255;              ///< white level (-), 1…65535
  std::vector<uint16_t> pixels;  ///< width·height grey levels, each in [0, maxval]

  /// Grey level at (row, col); row 0 is the top of the image. Precondition: indices in range.
  uint16_t at(int row, int col) const { return pixels[static_cast<size_t>(row) * width + col]; }
  /// Grey level at (row, col) scaled to [0, 1] (0 = black, 1 = maxval). Precondition: indices in range.
  double normalized(int row, int col) const { return static_cast<double>(at(row, col)) / maxval; }
};

/// Largest image accepted, in pixels (guards against absurd sizes in a corrupt header).
constexpr long long kPgmMaxPixels = 64LL * 1024 * 1024;

/// Parses a P2 or P5 image from memory. `name` is used in error messages only.
/// Throws std::runtime_error("<name>: <what is wrong>") for a bad magic number, a missing or non-numeric
/// width/height/maxval, a zero or oversized image, maxval outside 1…65535, a truncated raster, a
/// non-numeric ASCII sample, or a sample greater than maxval.
PgmImage parse_pgm(const std::string& bytes, const std::string& name);

/// Reads a P2 or P5 file. Throws std::runtime_error("<path>: <what is wrong>"), also when the file
/// cannot be opened, is a directory ("is a directory, not an image file") or is not a regular file.
PgmImage read_pgm(const std::string& path);

/// Encodes an image as P5 (binary = true) or P2. Throws std::invalid_argument when the image is
/// inconsistent (size mismatch, maxval out of range, a sample above maxval).
std::string encode_pgm(const PgmImage& image, bool binary);

/// Writes encode_pgm(image, binary) to `path`. Throws std::runtime_error("<path>: …") if it cannot write.
void write_pgm(const std::string& path, const PgmImage& image, bool binary);

}  // namespace sim
