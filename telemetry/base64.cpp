#include "telemetry/base64.h"

#include <cstdint>
#include <cstring>

namespace telemetry {
namespace {
const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string f32_base64(const std::vector<float>& v) {
  std::vector<uint8_t> bytes(v.size() * 4);
  for (std::size_t i = 0; i < v.size(); ++i) {
    uint32_t u;
    std::memcpy(&u, &v[i], 4);
    for (int k = 0; k < 4; ++k) bytes[4 * i + std::size_t(k)] = uint8_t(u >> (8 * k));
  }
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t n = (uint32_t(bytes[i]) << 16) | (uint32_t(bytes[i + 1]) << 8) | bytes[i + 2];
    out += kAlphabet[(n >> 18) & 63], out += kAlphabet[(n >> 12) & 63], out += kAlphabet[(n >> 6) & 63], out += kAlphabet[n & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t n = uint32_t(bytes[i]) << 16;
    out += kAlphabet[(n >> 18) & 63], out += kAlphabet[(n >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t n = (uint32_t(bytes[i]) << 16) | (uint32_t(bytes[i + 1]) << 8);
    out += kAlphabet[(n >> 18) & 63], out += kAlphabet[(n >> 12) & 63], out += kAlphabet[(n >> 6) & 63], out += '=';
  }
  return out;
}

bool f32_unbase64(const std::string& text, std::vector<float>* values) {
  int val[256];
  for (int& x : val) x = -1;
  for (int i = 0; i < 64; ++i) val[uint8_t(kAlphabet[i])] = i;
  std::vector<uint8_t> bytes;
  uint32_t acc = 0;
  int bits = 0;
  std::size_t k = 0;
  for (; k < text.size() && text[k] != '='; ++k) {
    const int d = val[uint8_t(text[k])];
    if (d < 0) return false;
    acc = (acc << 6) | uint32_t(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(uint8_t((acc >> bits) & 0xff));
    }
  }
  for (; k < text.size(); ++k)
    if (text[k] != '=') return false;
  if (bytes.size() % 4) return false;
  std::vector<float> out(bytes.size() / 4);
  for (std::size_t i = 0; i < out.size(); ++i) {
    uint32_t u = 0;
    for (int b = 0; b < 4; ++b) u |= uint32_t(bytes[4 * i + std::size_t(b)]) << (8 * b);
    std::memcpy(&out[i], &u, 4);
  }
  *values = std::move(out);
  return true;
}

}  // namespace telemetry
