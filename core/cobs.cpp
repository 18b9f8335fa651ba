#include "core/cobs.h"

namespace core {

size_t cobs_encode(const uint8_t* src, size_t n, uint8_t* dst, size_t cap) {
  if (dst == nullptr || cap < cobs_max_encoded_size(n)) return 0;
  size_t code_at = 0;  // where the current block's code byte goes
  size_t out = 1;
  uint8_t code = 1;    // 1 + data bytes in the current block
  for (size_t i = 0; i < n; ++i) {
    const uint8_t b = src[i];  // read before any write to the slot it may share (dst == src − 1)
    if (b == 0) {
      dst[code_at] = code;
      code_at = out++;
      code = 1;
    } else {
      dst[out++] = b;
      if (++code == 0xFF) {  // 254 data bytes: a full block without an implied zero
        dst[code_at] = code;
        if (i + 1 == n) return out;  // canonical form: no empty block after a full one at the end
        code_at = out++;
        code = 1;
      }
    }
  }
  dst[code_at] = code;
  return out;
}

CobsStatus cobs_decode(const uint8_t* src, size_t n, uint8_t* dst, size_t cap, size_t* out_len) {
  *out_len = 0;
  if (n == 0) return CobsStatus::kTruncated;
  size_t in = 0;
  size_t out = 0;
  while (in < n) {
    const uint8_t code = src[in++];
    if (code == 0) return CobsStatus::kZeroInInput;
    const size_t data = static_cast<size_t>(code) - 1u;
    if (data > n - in) return CobsStatus::kTruncated;
    if (data > cap - out) return CobsStatus::kOverflow;
    for (size_t k = 0; k < data; ++k) {
      const uint8_t b = src[in++];
      if (b == 0) return CobsStatus::kZeroInInput;
      dst[out++] = b;
    }
    if (code != 0xFF && in < n) {  // the implied zero, except after the last block
      if (out >= cap) return CobsStatus::kOverflow;
      dst[out++] = 0;
    }
  }
  *out_len = out;
  return CobsStatus::kOk;
}

}  // namespace core
