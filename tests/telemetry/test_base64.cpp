// Tests of telemetry/base64: float32 arrays to base64 and back, bit for bit (NaN, infinities, −0 and
// subnormals kept), against a hand-made vector, and text that is not base64 of whole floats refused.
#include "telemetry/base64.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace {

TEST(Base64, KnownVectorAndPadding) {
  // 1.0f is 00 00 80 3F little-endian.
  EXPECT_EQ(telemetry::f32_base64({1.0f}), "AACAPw==");
  EXPECT_EQ(telemetry::f32_base64({}), "");
  EXPECT_EQ(telemetry::f32_base64({1.0f, 1.0f, 1.0f}).size(), 16u);  // 12 bytes: no padding
}

TEST(Base64, RoundTripsEveryBit) {
  const std::vector<float> v = {0.0f, -0.0f, 1.5f, -3.25e-3f, std::numeric_limits<float>::infinity(),
                                -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
                                std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max()};
  for (size_t n = 0; n <= v.size(); ++n) {
    const std::vector<float> part(v.begin(), v.begin() + long(n));
    std::vector<float> back;
    ASSERT_TRUE(telemetry::f32_unbase64(telemetry::f32_base64(part), &back)) << n;
    ASSERT_EQ(back.size(), part.size());
    if (n > 0) {  // memcmp may not take a null pointer, even for no bytes
      EXPECT_EQ(std::memcmp(back.data(), part.data(), 4 * n), 0) << n;
    }
  }
}

TEST(Base64, RefusesWhatIsNotWholeFloats) {
  std::vector<float> out = {7.0f};
  for (const char* bad : {"AACA", "AACAPw=A", "AA!APw==", "AACAPwAA"}) {
    EXPECT_FALSE(telemetry::f32_unbase64(bad, &out)) << bad;
    EXPECT_EQ(out.size(), 1u) << "changed on failure";
  }
}

}  // namespace
