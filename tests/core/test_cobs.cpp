// Tests of core/cobs: the reference examples of Cheshire & Baker's byte stuffing, runs of 254/255 bytes,
// error cases of the buffer decoder, and decode(encode(x)) == x for arbitrary data.
#include "core/cobs.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <rapidcheck/gtest.h>

#include <vector>

namespace {

using Bytes = std::vector<uint8_t>;

Bytes encode(const Bytes& in) {
  Bytes out(core::cobs_max_encoded_size(in.size()));
  const size_t n = core::cobs_encode(in.data(), in.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

core::CobsStatus decode(const Bytes& in, Bytes& out, size_t cap = 1024) {
  out.assign(cap, 0xEE);
  size_t n = 0;
  const core::CobsStatus s = core::cobs_decode(in.data(), in.size(), out.data(), out.size(), &n);
  out.resize(n);
  return s;
}

Bytes range_bytes(int from, int to) {  // from..to inclusive
  Bytes b;
  for (int v = from; v <= to; ++v) b.push_back(static_cast<uint8_t>(v));
  return b;
}

Bytes concat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct Example {
  Bytes raw;
  Bytes encoded;
};

// The examples of the COBS literature (as listed e.g. on Wikipedia's COBS page), delimiter not included.
std::vector<Example> examples() {
  return {
      {{}, {0x01}},
      {{0x00}, {0x01, 0x01}},
      {{0x00, 0x00}, {0x01, 0x01, 0x01}},
      {{0x00, 0x11, 0x00}, {0x01, 0x02, 0x11, 0x01}},
      {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
      // 254 non-zero bytes: one full block, nothing after it.
      {range_bytes(0x01, 0xFE), concat({0xFF}, range_bytes(0x01, 0xFE))},
      // A zero, then 254 non-zero bytes.
      {concat({0x00}, range_bytes(0x01, 0xFE)), concat({0x01, 0xFF}, range_bytes(0x01, 0xFE))},
      // 255 non-zero bytes: a full block and a block of one.
      {range_bytes(0x01, 0xFF), concat(concat({0xFF}, range_bytes(0x01, 0xFE)), {0x02, 0xFF})},
      // 254 non-zero bytes then a trailing zero.
      {concat(range_bytes(0x02, 0xFF), {0x00}), concat(concat({0xFF}, range_bytes(0x02, 0xFF)), {0x01, 0x01})},
      // 253 non-zero, a zero, one more byte.
      {concat(range_bytes(0x03, 0xFF), {0x00, 0x01}), concat(concat({0xFE}, range_bytes(0x03, 0xFF)), {0x02, 0x01})},
  };
}

// Tests the encoder against every reference example, byte for byte.
TEST(Cobs, ReferenceExamplesEncode) {
  for (const Example& e : examples()) {
    EXPECT_EQ(encode(e.raw), e.encoded) << "input of " << e.raw.size() << " bytes";
  }
}

// Tests the decoder against every reference example.
TEST(Cobs, ReferenceExamplesDecode) {
  for (const Example& e : examples()) {
    Bytes out;
    ASSERT_EQ(decode(e.encoded, out), core::CobsStatus::kOk);
    EXPECT_EQ(out, e.raw);
  }
}

// Tests that the non-canonical trailing empty block after a full block is still accepted by the decoder.
TEST(Cobs, DecoderAcceptsTrailingEmptyBlock) {
  Bytes out;
  ASSERT_EQ(decode(concat(concat({0xFF}, range_bytes(0x01, 0xFE)), {0x01}), out), core::CobsStatus::kOk);
  EXPECT_EQ(out, range_bytes(0x01, 0xFE));
}

// Tests that the encoder refuses a buffer smaller than the bound and writes nothing.
TEST(Cobs, EncoderNeedsTheBound) {
  const Bytes in = {1, 2, 3};
  Bytes out(core::cobs_max_encoded_size(in.size()) - 1, 0xEE);
  EXPECT_EQ(core::cobs_encode(in.data(), in.size(), out.data(), out.size()), 0u);
  EXPECT_EQ(out, Bytes(out.size(), 0xEE));
  EXPECT_EQ(core::cobs_max_encoded_size(0), 1u);
  EXPECT_EQ(core::cobs_max_encoded_size(254), 256u);
}

// Tests in-place encoding with dst == src − 1 (how the frame encoder uses it) for every length up to 254.
TEST(Cobs, InPlaceOneByteBefore) {
  for (size_t n = 0; n <= 254; ++n) {
    Bytes raw(n);
    for (size_t i = 0; i < n; ++i) raw[i] = static_cast<uint8_t>((i * 37) % 7 == 0 ? 0 : i + 1);
    Bytes buf(n + 2, 0xEE);
    std::copy(raw.begin(), raw.end(), buf.begin() + 1);
    const size_t k = core::cobs_encode(buf.data() + 1, n, buf.data(), buf.size());
    buf.resize(k);
    EXPECT_EQ(buf, encode(raw)) << n;
  }
}

// Tests each error class of the buffer decoder.
TEST(Cobs, DecodeErrors) {
  Bytes out;
  EXPECT_EQ(decode({}, out), core::CobsStatus::kTruncated);
  EXPECT_EQ(decode({0x05, 0x11, 0x22}, out), core::CobsStatus::kTruncated);  // announces 4 data bytes
  EXPECT_EQ(decode({0x03, 0x11, 0x00}, out), core::CobsStatus::kZeroInInput);
  EXPECT_EQ(decode({0x00}, out), core::CobsStatus::kZeroInInput);
  EXPECT_EQ(decode({0x05, 0x11, 0x22, 0x33, 0x44}, out, 3), core::CobsStatus::kOverflow);
  EXPECT_EQ(decode({0x02, 0x11, 0x02, 0x22}, out, 1), core::CobsStatus::kOverflow);  // the implied zero
  EXPECT_TRUE(out.empty());
}

// Tests decode(encode(x)) == x and that the encoding holds no zero and respects the size bound.
RC_GTEST_PROP(Cobs, RoundTrip, (const std::vector<uint8_t>& data)) {
  const Bytes enc = encode(data);
  RC_ASSERT(!enc.empty());
  RC_ASSERT(enc.size() <= core::cobs_max_encoded_size(data.size()));
  for (uint8_t b : enc) RC_ASSERT(b != 0);
  Bytes out;
  RC_ASSERT(decode(enc, out, data.size() + 1) == core::CobsStatus::kOk);
  RC_ASSERT(out == data);
}

// Tests the round trip on long zero-free runs around the 254-byte block limit, with zeros mixed in.
RC_GTEST_PROP(Cobs, RoundTripLongRuns, ()) {
  const size_t run = *rc::gen::inRange<size_t>(250, 520);
  const bool zero_at_start = *rc::gen::arbitrary<bool>();
  const bool zero_at_end = *rc::gen::arbitrary<bool>();
  Bytes data;
  if (zero_at_start) data.push_back(0);
  for (size_t i = 0; i < run; ++i) data.push_back(static_cast<uint8_t>(1 + i % 255));
  if (zero_at_end) data.push_back(0);
  const Bytes enc = encode(data);
  for (uint8_t b : enc) RC_ASSERT(b != 0);
  Bytes out;
  RC_ASSERT(decode(enc, out, data.size()) == core::CobsStatus::kOk);
  RC_ASSERT(out == data);
}

}  // namespace
