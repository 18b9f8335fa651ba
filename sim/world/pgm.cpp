#include "sim/world/pgm.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace sim {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A cursor over the file bytes that knows the file name for its error messages.
class Cursor {
 public:
  Cursor(const std::string& bytes, const std::string& name) : s_(bytes), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(name_ + ": " + what); }

  // Skips whitespace and `#` comments (a comment runs to the end of its line).
  void skip_space_and_comments() {
    while (pos_ < s_.size()) {
      if (is_space(s_[pos_])) {
        ++pos_;
      } else if (s_[pos_] == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n' && s_[pos_] != '\r') ++pos_;
      } else {
        break;
      }
    }
  }

  // Reads an unsigned decimal number preceded by optional whitespace/comments. `what` names it in errors.
  long long read_number(const char* what) {
    skip_space_and_comments();
    if (pos_ >= s_.size()) fail(std::string("unexpected end of file while reading ") + what);
    if (!is_digit(s_[pos_])) {
      fail(std::string(what) + " is not a non-negative decimal number (found '" + printable(s_[pos_]) + "')");
    }
    long long v = 0;
    while (pos_ < s_.size() && is_digit(s_[pos_])) {
      v = v * 10 + (s_[pos_] - '0');
      if (v > 1000000000LL) fail(std::string(what) + " is too large");
      ++pos_;
    }
    if (pos_ < s_.size() && !is_space(s_[pos_]) && s_[pos_] != '#') {
      fail(std::string(what) + " is followed by '" + printable(s_[pos_]) + "' instead of whitespace");
    }
    return v;
  }

  size_t pos() const { return pos_; }
  void advance(size_t n) { pos_ += n; }
  size_t remaining() const { return s_.size() - pos_; }
  unsigned char byte(size_t offset) const { return static_cast<unsigned char>(s_[pos_ + offset]); }
  bool at_end() const { return pos_ >= s_.size(); }
  char peek() const { return s_[pos_]; }

 private:
  static std::string printable(char c) {
    if (c >= 32 && c < 127) return std::string(1, c);
    std::ostringstream o;
    o << "\\x" << std::hex << (static_cast<unsigned>(static_cast<unsigned char>(c)));
    return o.str();
  }
  const std::string& s_;
  const std::string& name_;
  size_t pos_ = 0;
};

}  // namespace

PgmImage parse_pgm(const std::string& bytes, const std::string& name) {
  Cursor cur(bytes, name);
  if (bytes.size() < 2) cur.fail("file too short to be a PGM image (expected magic number P2 or P5)");
  const bool binary = bytes[0] == 'P' && bytes[1] == '5';
  const bool ascii = bytes[0] == 'P' && bytes[1] == '2';
  if (!binary && !ascii) {
    cur.fail("bad magic number '" + bytes.substr(0, 2) + "' (expected P2 or P5 grey-level PGM)");
  }
  cur.advance(2);
  if (!cur.at_end() && !is_space(cur.peek()) && cur.peek() != '#') {
    cur.fail("bad magic number (expected whitespace after P2/P5)");
  }

  PgmImage img;
  const long long w = cur.read_number("width");
  const long long h = cur.read_number("height");
  const long long maxval = cur.read_number("maxval");
  if (w <= 0 || h <= 0) cur.fail("image size " + std::to_string(w) + "x" + std::to_string(h) + " is empty");
  if (w * h > kPgmMaxPixels) {
    cur.fail("image size " + std::to_string(w) + "x" + std::to_string(h) + " exceeds the limit of " +
             std::to_string(kPgmMaxPixels) + " pixels");
  }
  if (maxval < 1 || maxval > 65535) cur.fail("bad maxval " + std::to_string(maxval) + " (must be 1..65535)");
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<int>(maxval);
  const size_t n = static_cast<size_t>(w * h);
  img.pixels.resize(n);

  if (binary) {
    // Exactly one whitespace character separates maxval from the raster.
    if (cur.at_end()) cur.fail("truncated: no raster after the header");
    if (!is_space(cur.peek())) cur.fail("expected a single whitespace character between maxval and the raster");
    cur.advance(1);
    const size_t bytes_per_sample = maxval < 256 ? 1 : 2;
    const size_t need = n * bytes_per_sample;
    if (cur.remaining() < need) {
      cur.fail("truncated raster: expected " + std::to_string(need) + " bytes of pixel data, found " +
               std::to_string(cur.remaining()));
    }
    for (size_t i = 0; i < n; ++i) {
      const unsigned v = bytes_per_sample == 1 ? cur.byte(i) : (cur.byte(2 * i) << 8u) | cur.byte(2 * i + 1);
      if (v > static_cast<unsigned>(maxval)) {
        cur.fail("pixel " + std::to_string(i) + " (row " + std::to_string(i / w) + ", column " + std::to_string(i % w) +
                 ") has value " + std::to_string(v) + " above maxval " + std::to_string(maxval));
      }
      img.pixels[i] = static_cast<uint16_t>(v);
    }
  } else {
    for (size_t i = 0; i < n; ++i) {
      cur.skip_space_and_comments();
      if (cur.at_end()) {
        cur.fail("truncated raster: expected " + std::to_string(n) + " samples, found " + std::to_string(i));
      }
      const long long v = cur.read_number("pixel value");
      if (v > maxval) {
        cur.fail("pixel " + std::to_string(i) + " (row " + std::to_string(i / w) + ", column " + std::to_string(i % w) +
                 ") has value " + std::to_string(v) + " above maxval " + std::to_string(maxval));
      }
      img.pixels[i] = static_cast<uint16_t>(v);
    }
  }
  return img;
}

PgmImage read_pgm(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory, not an image file");
  // A device or pipe (/dev/zero) would be read forever.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + ": is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file for reading");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path + ": read error");
  return parse_pgm(bytes, path);
}

std::string encode_pgm(const PgmImage& image, bool binary) {
  if (image.width <= 0 || image.height <= 0) throw std::invalid_argument("encode_pgm: empty image");
  if (image.maxval < 1 || image.maxval > 65535) throw std::invalid_argument("encode_pgm: maxval out of 1..65535");
  const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  if (image.pixels.size() != n) throw std::invalid_argument("encode_pgm: pixel count != width*height");
  std::ostringstream o;
  o << (binary ? "P5" : "P2") << "\n" << image.width << " " << image.height << "\n" << image.maxval << "\n";
  for (size_t i = 0; i < n; ++i) {
    const unsigned v = image.pixels[i];
    if (v > static_cast<unsigned>(image.maxval)) throw std::invalid_argument("encode_pgm: sample above maxval");
    if (binary) {
      if (image.maxval >= 256) o.put(static_cast<char>((v >> 8u) & 0xFFu));
      o.put(static_cast<char>(v & 0xFFu));
    } else {
      o << v << (((i + 1) % static_cast<size_t>(image.width)) == 0 ? '\n' : ' ');
    }
  }
  return o.str();
}

void write_pgm(const std::string& path, const PgmImage& image, bool binary) {
  const std::string bytes = encode_pgm(image, binary);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open file for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path + ": write error");
}

}  // namespace sim
