#pragma once
/// \file cobs.h
/// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): re-codes a byte string so that it contains no
/// 0x00, which is then free to delimit frames on the serial line. Each block is a code byte c (1..255)
/// followed by c − 1 non-zero data bytes; a block with c < 255 stands for its data followed by one 0x00,
/// except at the end of the frame; c = 255 is 254 data bytes with no zero. Overhead: one byte per 254
/// bytes, plus one. The streaming decoder of frames is in protocol.h; these are the buffer forms.
#include <stddef.h>
#include <stdint.h>

namespace core {

/// An upper bound of the encoded size of n input bytes (without the 0x00 delimiter): n + n/254 + 1. The
/// exact size is n + 1 plus one byte for every zero-free run of 254 bytes that is followed by more data.
constexpr size_t cobs_max_encoded_size(size_t n) { return n + n / 254u + 1u; }

/// Encodes n bytes of src into dst (capacity cap) and returns the encoded length (≥ 1, no 0x00 in it, no
/// delimiter appended), in the canonical form of Cheshire & Baker (no empty block after a final full
/// 254-byte block). Returns 0, writing nothing, when dst is null or cap < cobs_max_encoded_size(n).
/// Buffers must not overlap, with one exception used by the frame encoder: dst == src − 1 is allowed when
/// n ≤ 254 (every byte is read before its slot is written).
size_t cobs_encode(const uint8_t* src, size_t n, uint8_t* dst, size_t cap);

/// Result of cobs_decode.
enum class CobsStatus : uint8_t {
  kOk,          ///< decoded
  kZeroInInput, ///< a 0x00 inside the encoded data (it must have been stripped as the delimiter)
  kTruncated,   ///< the last code byte announces more bytes than there are (or n == 0)
  kOverflow,    ///< the decoded data does not fit in cap
};

/// Decodes n encoded bytes (without the delimiter) into dst (capacity cap); on kOk *out_len is the
/// decoded length, otherwise it is 0 and dst holds garbage. Buffers must not overlap. out_len must not
/// be null.
CobsStatus cobs_decode(const uint8_t* src, size_t n, uint8_t* dst, size_t cap, size_t* out_len);

}  // namespace core
