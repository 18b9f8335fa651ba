// Tests of core/crc: CRC-16/CCITT-FALSE against the catalogue check value and a bit-by-bit reference.
#include "core/crc.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <rapidcheck/gtest.h>

#include <cstring>
#include <vector>

namespace {

// The textbook MSB-first shift register: for each bit, shift left and xor the polynomial on carry-out.
uint16_t crc_bitwise(const std::vector<uint8_t>& data) {
  uint16_t crc = 0xFFFF;
  for (uint8_t byte : data) {
    crc ^= static_cast<uint16_t>(byte << 8);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021) : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::vector<uint8_t> bytes_of(const char* s) { return std::vector<uint8_t>(s, s + std::strlen(s)); }

// Tests the catalogue check value of CRC-16/CCITT-FALSE: "123456789" → 0x29B1.
TEST(Crc, CheckValue) {
  const std::vector<uint8_t> d = bytes_of("123456789");
  EXPECT_EQ(core::crc16_ccitt(d.data(), d.size()), 0x29B1);
  EXPECT_EQ(crc_bitwise(d), 0x29B1);  // the reference agrees with the catalogue too
}

// Tests that no data leaves the initial value, and one known single byte ("A" → 0xB915).
TEST(Crc, EmptyAndSingleByte) {
  EXPECT_EQ(core::crc16_ccitt(nullptr, 0), 0xFFFF);
  const uint8_t a = 'A';
  EXPECT_EQ(core::crc16_ccitt(&a, 1), 0xB915);
}

// Tests that feeding in pieces, or byte by byte, equals the one-shot CRC.
TEST(Crc, IncrementalEqualsOneShot) {
  const std::vector<uint8_t> d = bytes_of("georover frame payload");
  const uint16_t whole = core::crc16_ccitt(d.data(), d.size());
  const uint16_t first = core::crc16_ccitt(d.data(), 7);
  EXPECT_EQ(core::crc16_ccitt(d.data() + 7, d.size() - 7, first), whole);
  uint16_t c = core::kCrc16Init;
  for (uint8_t b : d) c = core::crc16_ccitt_update(c, b);
  EXPECT_EQ(c, whole);
}

// Tests that any single-bit error in a frame changes the CRC (the polynomial detects all 1-bit errors).
TEST(Crc, DetectsEverySingleBitFlip) {
  std::vector<uint8_t> d = bytes_of("0123456789abcdef0123456789abcdef");
  const uint16_t good = core::crc16_ccitt(d.data(), d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      d[i] ^= static_cast<uint8_t>(1u << bit);
      EXPECT_NE(core::crc16_ccitt(d.data(), d.size()), good) << i << ":" << bit;
      d[i] ^= static_cast<uint8_t>(1u << bit);
    }
  }
}

// Tests the one-byte update exhaustively: from every 16-bit state, every byte gives the state the bit-by-bit
// shift register reaches (so any data, from any starting value, gives the reference CRC).
TEST(Crc, UpdateMatchesShiftRegisterForEveryStateAndByte) {
  int mismatches = 0;
  for (uint32_t state = 0; state <= 0xFFFF; ++state) {
    for (uint32_t byte = 0; byte <= 0xFF; ++byte) {
      uint16_t ref = static_cast<uint16_t>(state ^ (byte << 8));
      for (int bit = 0; bit < 8; ++bit) {
        ref = (ref & 0x8000) ? static_cast<uint16_t>((ref << 1) ^ 0x1021) : static_cast<uint16_t>(ref << 1);
      }
      mismatches += core::crc16_ccitt_update(static_cast<uint16_t>(state), static_cast<uint8_t>(byte)) != ref;
    }
  }
  EXPECT_EQ(mismatches, 0);
}

// Tests that the byte-at-a-time form equals the bit-by-bit shift register on arbitrary data.
RC_GTEST_PROP(Crc, MatchesBitwiseReference, (const std::vector<uint8_t>& data)) {
  RC_ASSERT(core::crc16_ccitt(data.data(), data.size()) == crc_bitwise(data));
}

// Tests that a CRC continued from any intermediate value equals the byte-by-byte update chain.
RC_GTEST_PROP(Crc, ContinuedEqualsUpdateChain, (const std::vector<uint8_t>& data, uint16_t start)) {
  uint16_t chain = start;
  for (uint8_t b : data) chain = core::crc16_ccitt_update(chain, b);
  RC_ASSERT(core::crc16_ccitt(data.data(), data.size(), start) == chain);
}

}  // namespace
