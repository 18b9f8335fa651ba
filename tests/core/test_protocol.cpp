// Tests of core/protocol: frame layout, every message's round trip, each error class of the streaming
// decoder, resynchronisation after garbage, frames split across feed calls, and fixed-point conversion.
#include "core/protocol.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "core/cobs.h"
#include "core/crc.h"

namespace {

using core::proto::DecodeStatus;
using core::proto::Message;
using core::proto::MsgType;
using Bytes = std::vector<uint8_t>;

// The version byte docs/protocol.md specifies (the raw frames below are built by hand with it).
constexpr uint8_t kV = 2;

Bytes frame_of(const Message& m) {
  Bytes out(core::proto::kMaxWireBytes);
  const size_t n = core::proto::encode_frame(m, out.data(), out.size());
  out.resize(n);
  return out;
}

// A frame built by hand from raw payload bytes (version, type, seq, body): CRC appended (optionally
// corrupted), COBS-encoded with the test's own buffer encoder, delimiter appended.
Bytes raw_frame(const Bytes& payload, bool corrupt_crc = false) {
  Bytes p = payload;
  uint16_t crc = core::crc16_ccitt(p.data(), p.size());
  if (corrupt_crc) crc ^= 0x0100;
  p.push_back(static_cast<uint8_t>(crc));
  p.push_back(static_cast<uint8_t>(crc >> 8));
  Bytes out(core::cobs_max_encoded_size(p.size()) + 1);
  const size_t n = core::cobs_encode(p.data(), p.size(), out.data(), out.size());
  out.resize(n);
  out.push_back(0);
  return out;
}

// Undoes the wire encoding: strips the delimiter and COBS-decodes (the independent buffer decoder).
Bytes unwire(const Bytes& frame) {
  EXPECT_FALSE(frame.empty());
  EXPECT_EQ(frame.back(), 0);
  Bytes out(512);
  size_t n = 0;
  EXPECT_EQ(core::cobs_decode(frame.data(), frame.size() - 1, out.data(), out.size(), &n), core::CobsStatus::kOk);
  out.resize(n);
  return out;
}

template <typename Decoder>
std::vector<Message> feed_all(Decoder& d, const Bytes& bytes) {
  std::vector<Message> got;
  for (uint8_t b : bytes) {
    Message m;
    if (d.feed(b, m) == DecodeStatus::kMessage) got.push_back(m);
  }
  return got;
}

Message make(MsgType t, uint8_t seq) {
  Message m;
  std::memset(&m, 0, sizeof(m));
  m.type = t;
  m.seq = seq;
  return m;
}

core::proto::Telemetry sample_telemetry() {
  core::proto::Telemetry t;
  std::memset(&t, 0, sizeof(t));
  t.time_ms = 0x04030201u;
  t.wheel_speed_crad_s[0] = -1234;
  t.wheel_speed_crad_s[1] = 5678;
  t.wheel_setpoint_crad_s[0] = 1000;
  t.wheel_setpoint_crad_s[1] = -1000;
  t.duty[0] = -255;
  t.duty[1] = 254;
  t.current_ma[0] = core::proto::kNotAvailableI16;
  t.current_ma[1] = 1500;
  t.encoder_counts[0] = -2000000000;
  t.encoder_counts[1] = 0x0A0B0C0D;
  t.odom_dx_mm = 41;
  t.odom_dy_mm = -3;
  t.odom_dyaw_mrad = 17;
  t.gyro_z_mrad_s = -250;
  t.accel_mm_s2[0] = 100;
  t.accel_mm_s2[1] = -200;
  t.accel_mm_s2[2] = 9807;
  t.tilt_mrad = 35;
  t.gas_adc[0] = 1023;
  t.gas_adc[1] = 7;
  t.geiger_counts = 0xDEADBEEFu;
  t.temperature_cdeg_c = -1525;
  t.mode = 2;
  t.status = 0x1B;
  t.faults_active = 0x0042;
  t.faults_latched = 0xC043;
  t.loop_period_us_max = 5100;
  t.loop_exec_us_max = 812;
  t.rx = core::proto::DecoderCounters{60000, 1, 2, 3, 4, 5, 6, 7};
  t.tx_dropped = 0xBEEF;
  t.reset_flags = 0x0C;
  return t;
}

// One message of every type with distinctive field values (all bytes non-trivial where possible).
std::vector<Message> one_of_each() {
  std::vector<Message> v;
  Message m = make(MsgType::kSetWheelSpeeds, 1);
  m.set_wheel_speeds = {-1200, 3456};
  v.push_back(m);
  m = make(MsgType::kSetTwist, 2);
  m.set_twist = {-825, 625};
  v.push_back(m);
  m = make(MsgType::kSetMode, 3);
  m.set_mode = {2};
  v.push_back(m);
  v.push_back(make(MsgType::kHeartbeat, 4));
  m = make(MsgType::kSetPidGains, 5);
  m.set_pid_gains = {500, 100, 50};
  v.push_back(m);
  m = make(MsgType::kScanControl, 6);
  m.scan_control.run = 1;
  m.scan_control.step_period_ms = 33;
  v.push_back(m);
  m = make(MsgType::kClearFaults, 7);
  m.clear_faults = {0x8001};
  v.push_back(m);
  m = make(MsgType::kTelemetry, 8);
  m.telemetry = sample_telemetry();
  v.push_back(m);
  m = make(MsgType::kScanBatch, 9);
  m.scan_batch.count = 3;
  m.scan_batch.points[0] = {0, 340, 0x70};
  m.scan_batch.points[1] = {180, 0xFFFF, 0x44};
  m.scan_batch.points[2] = {35820, 2000, 0x53};
  v.push_back(m);
  m = make(MsgType::kFaultEvent, 10);
  m.fault_event = {123456789u, 0x0002, 0x0002, 0x4002};
  v.push_back(m);
  m = make(MsgType::kAck, 11);
  m.ack = {0x03, 42, 2};
  v.push_back(m);
  return v;
}

// Field-by-field comparison, independent of the codec.
void expect_same(const Message& a, const Message& b) {
  ASSERT_EQ(a.type, b.type);
  EXPECT_EQ(a.seq, b.seq);
  switch (a.type) {
    case MsgType::kSetWheelSpeeds:
      EXPECT_EQ(a.set_wheel_speeds.left_crad_s, b.set_wheel_speeds.left_crad_s);
      EXPECT_EQ(a.set_wheel_speeds.right_crad_s, b.set_wheel_speeds.right_crad_s);
      break;
    case MsgType::kSetTwist:
      EXPECT_EQ(a.set_twist.v_mm_s, b.set_twist.v_mm_s);
      EXPECT_EQ(a.set_twist.omega_mrad_s, b.set_twist.omega_mrad_s);
      break;
    case MsgType::kSetMode: EXPECT_EQ(a.set_mode.mode, b.set_mode.mode); break;
    case MsgType::kHeartbeat: break;
    case MsgType::kSetPidGains:
      EXPECT_EQ(a.set_pid_gains.kp_mv_per_radps, b.set_pid_gains.kp_mv_per_radps);
      EXPECT_EQ(a.set_pid_gains.ki_mv_per_rad, b.set_pid_gains.ki_mv_per_rad);
      EXPECT_EQ(a.set_pid_gains.kd_mv_per_radps2, b.set_pid_gains.kd_mv_per_radps2);
      break;
    case MsgType::kScanControl:
      EXPECT_EQ(a.scan_control.run, b.scan_control.run);
      EXPECT_EQ(a.scan_control.step_period_ms, b.scan_control.step_period_ms);
      break;
    case MsgType::kClearFaults: EXPECT_EQ(a.clear_faults.mask, b.clear_faults.mask); break;
    case MsgType::kTelemetry: {
      const core::proto::Telemetry& x = a.telemetry;
      const core::proto::Telemetry& y = b.telemetry;
      EXPECT_EQ(x.time_ms, y.time_ms);
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(x.wheel_speed_crad_s[i], y.wheel_speed_crad_s[i]);
        EXPECT_EQ(x.wheel_setpoint_crad_s[i], y.wheel_setpoint_crad_s[i]);
        EXPECT_EQ(x.duty[i], y.duty[i]);
        EXPECT_EQ(x.current_ma[i], y.current_ma[i]);
        EXPECT_EQ(x.encoder_counts[i], y.encoder_counts[i]);
        EXPECT_EQ(x.gas_adc[i], y.gas_adc[i]);
      }
      EXPECT_EQ(x.odom_dx_mm, y.odom_dx_mm);
      EXPECT_EQ(x.odom_dy_mm, y.odom_dy_mm);
      EXPECT_EQ(x.odom_dyaw_mrad, y.odom_dyaw_mrad);
      EXPECT_EQ(x.gyro_z_mrad_s, y.gyro_z_mrad_s);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(x.accel_mm_s2[i], y.accel_mm_s2[i]);
      EXPECT_EQ(x.tilt_mrad, y.tilt_mrad);
      EXPECT_EQ(x.geiger_counts, y.geiger_counts);
      EXPECT_EQ(x.temperature_cdeg_c, y.temperature_cdeg_c);
      EXPECT_EQ(x.mode, y.mode);
      EXPECT_EQ(x.status, y.status);
      EXPECT_EQ(x.faults_active, y.faults_active);
      EXPECT_EQ(x.faults_latched, y.faults_latched);
      EXPECT_EQ(x.loop_period_us_max, y.loop_period_us_max);
      EXPECT_EQ(x.loop_exec_us_max, y.loop_exec_us_max);
      EXPECT_EQ(x.rx.frames_ok, y.rx.frames_ok);
      EXPECT_EQ(x.rx.truncated, y.rx.truncated);
      EXPECT_EQ(x.rx.crc_errors, y.rx.crc_errors);
      EXPECT_EQ(x.rx.oversized, y.rx.oversized);
      EXPECT_EQ(x.rx.unknown_type, y.rx.unknown_type);
      EXPECT_EQ(x.rx.bad_version, y.rx.bad_version);
      EXPECT_EQ(x.rx.bad_length, y.rx.bad_length);
      EXPECT_EQ(x.rx.seq_gaps, y.rx.seq_gaps);
      EXPECT_EQ(x.tx_dropped, y.tx_dropped);
      EXPECT_EQ(x.reset_flags, y.reset_flags);
      break;
    }
    case MsgType::kScanBatch:
      ASSERT_EQ(a.scan_batch.count, b.scan_batch.count);
      for (int i = 0; i < a.scan_batch.count; ++i) {
        EXPECT_EQ(a.scan_batch.points[i].angle_cdeg, b.scan_batch.points[i].angle_cdeg);
        EXPECT_EQ(a.scan_batch.points[i].range_mm, b.scan_batch.points[i].range_mm);
        EXPECT_EQ(a.scan_batch.points[i].status_flags, b.scan_batch.points[i].status_flags);
      }
      break;
    case MsgType::kFaultEvent:
      EXPECT_EQ(a.fault_event.time_ms, b.fault_event.time_ms);
      EXPECT_EQ(a.fault_event.raised, b.fault_event.raised);
      EXPECT_EQ(a.fault_event.active, b.fault_event.active);
      EXPECT_EQ(a.fault_event.latched, b.fault_event.latched);
      break;
    case MsgType::kAck:
      EXPECT_EQ(a.ack.acked_type, b.ack.acked_type);
      EXPECT_EQ(a.ack.acked_seq, b.ack.acked_seq);
      EXPECT_EQ(a.ack.result, b.ack.result);
      break;
  }
}

bool counters_equal(const core::proto::DecoderCounters& a, const core::proto::DecoderCounters& b) {
  return a.frames_ok == b.frames_ok && a.truncated == b.truncated && a.crc_errors == b.crc_errors &&
         a.oversized == b.oversized && a.unknown_type == b.unknown_type && a.bad_version == b.bad_version &&
         a.bad_length == b.bad_length && a.seq_gaps == b.seq_gaps;
}

// Tests the byte layout of one frame by hand: header, little-endian body, CRC low byte first, COBS, 0x00.
TEST(Protocol, FrameLayoutByHand) {
  Message m = make(MsgType::kSetWheelSpeeds, 7);
  m.set_wheel_speeds = {0x1234, -2};
  const Bytes wire = frame_of(m);
  const Bytes payload = unwire(wire);
  const Bytes expected_head = {kV, 0x01, 0x07, 0x34, 0x12, 0xFE, 0xFF};
  ASSERT_EQ(payload.size(), expected_head.size() + 2);
  EXPECT_EQ(Bytes(payload.begin(), payload.begin() + 7), expected_head);
  const uint16_t crc = core::crc16_ccitt(expected_head.data(), expected_head.size());
  EXPECT_EQ(payload[7], crc & 0xFF);
  EXPECT_EQ(payload[8], crc >> 8);
  // No zero inside the frame; exactly one trailing delimiter; body + 7 bytes in all.
  for (size_t i = 0; i + 1 < wire.size(); ++i) EXPECT_NE(wire[i], 0);
  EXPECT_EQ(wire.size(), 4u + 7u);
  EXPECT_EQ(wire, raw_frame(expected_head));
}

// Tests the worked examples of docs/protocol.md byte for byte (CRCs checked with an independent bit-by-bit
// CRC-16/CCITT-FALSE: 0x10BA, 0x3E9D, 0x782C).
TEST(Protocol, DocsWorkedExamples) {
  Message m = make(MsgType::kSetMode, 0);
  m.set_mode.mode = 2;
  EXPECT_EQ(frame_of(m), (Bytes{0x03, 0x02, 0x03, 0x04, 0x02, 0xBA, 0x10, 0x00}));
  EXPECT_EQ(frame_of(make(MsgType::kHeartbeat, 5)), (Bytes{0x06, 0x02, 0x04, 0x05, 0x9D, 0x3E, 0x00}));
  m = make(MsgType::kSetWheelSpeeds, 1);
  m.set_wheel_speeds = {1000, 1200};
  EXPECT_EQ(frame_of(m), (Bytes{0x0A, 0x02, 0x01, 0x01, 0xE8, 0x03, 0xB0, 0x04, 0x2C, 0x78, 0x00}));
}

// Tests the Telemetry body offsets documented in docs/protocol.md (payload offset = body offset + 3).
TEST(Protocol, TelemetryOffsetsMatchTheDocs) {
  Message m = make(MsgType::kTelemetry, 0);
  m.telemetry = sample_telemetry();
  const Bytes p = unwire(frame_of(m));
  ASSERT_EQ(p.size(), 3u + 83u + 2u);
  EXPECT_EQ(p[0], kV);
  auto u16 = [&](size_t body_off) { return static_cast<uint16_t>(p[3 + body_off] | (p[4 + body_off] << 8)); };
  auto u32 = [&](size_t body_off) {
    return static_cast<uint32_t>(u16(body_off)) | (static_cast<uint32_t>(u16(body_off + 2)) << 16);
  };
  EXPECT_EQ(p[3], 0x01);  // time_ms little-endian: 0x04030201 → 01 02 03 04
  EXPECT_EQ(p[6], 0x04);
  EXPECT_EQ(static_cast<int16_t>(u16(4)), -1234);
  EXPECT_EQ(static_cast<int16_t>(u16(6)), 5678);
  EXPECT_EQ(static_cast<int16_t>(u16(12)), -255);
  EXPECT_EQ(static_cast<int16_t>(u16(16)), -32768);
  EXPECT_EQ(static_cast<int32_t>(u32(20)), -2000000000);
  EXPECT_EQ(u32(24), 0x0A0B0C0Du);
  EXPECT_EQ(static_cast<int16_t>(u16(28)), 41);
  EXPECT_EQ(static_cast<int16_t>(u16(34)), -250);
  EXPECT_EQ(u16(40), 9807);
  EXPECT_EQ(u16(42), 35);
  EXPECT_EQ(u16(44), 1023);
  EXPECT_EQ(u32(48), 0xDEADBEEFu);
  EXPECT_EQ(static_cast<int16_t>(u16(52)), -1525);
  EXPECT_EQ(p[3 + 54], 2);
  EXPECT_EQ(p[3 + 55], 0x1B);
  EXPECT_EQ(u16(56), 0x0042);
  EXPECT_EQ(u16(58), 0xC043);
  EXPECT_EQ(u16(60), 5100);
  EXPECT_EQ(u16(64), 60000);
  EXPECT_EQ(u16(78), 7);
  EXPECT_EQ(u16(80), 0xBEEF);
  EXPECT_EQ(p[3 + 82], 0x0C);  // reset_flags (version 2): watchdog | brown-out
}

// Tests the version rule of docs/protocol.md: frames carry version 2, and a version-1 Telemetry (the old
// 82-byte body, good CRC) is dropped as bad_version, not misread with the new layout.
TEST(Protocol, VersionTwoOnlyOldTelemetryRefused) {
  EXPECT_EQ(core::proto::kProtocolVersion, 2);
  Message m = make(MsgType::kTelemetry, 0);
  m.telemetry = sample_telemetry();
  Bytes old = unwire(frame_of(m));
  ASSERT_EQ(old.size(), 3u + 83u + 2u);
  old.resize(3 + 82);  // payload of version 1: header + 82-byte body
  old[0] = 1;
  core::proto::HostDecoder d;
  EXPECT_TRUE(feed_all(d, raw_frame(old)).empty());
  EXPECT_EQ(d.counters().bad_version, 1);
  EXPECT_EQ(d.counters().frames_ok, 0);
}

// Tests the ScanControl and ScanBatch layouts (step period first; 5-byte points after the count).
TEST(Protocol, ScanLayouts) {
  Message m = make(MsgType::kScanControl, 0);
  m.scan_control.run = 1;
  m.scan_control.step_period_ms = 0x0102;
  EXPECT_EQ(unwire(frame_of(m)), unwire(raw_frame({kV, 0x06, 0, 0x02, 0x01, 0x01})));
  m = make(MsgType::kScanBatch, 0);
  m.scan_batch.count = 2;
  m.scan_batch.points[0] = {0x0A0B, 0x0C0D, 0x0E};
  m.scan_batch.points[1] = {0x1A1B, 0x1C1D, 0x1E};
  EXPECT_EQ(frame_of(m), raw_frame({kV, 0x82, 0, 2, 0x0B, 0x0A, 0x0D, 0x0C, 0x0E, 0x1B, 0x1A, 0x1D, 0x1C, 0x1E}));
}

// Tests that every message type survives encode → streaming decode unchanged.
TEST(Protocol, EveryMessageRoundTrips) {
  core::proto::HostDecoder d;
  for (const Message& m : one_of_each()) {
    const Bytes wire = frame_of(m);
    ASSERT_FALSE(wire.empty()) << static_cast<int>(m.type);
    EXPECT_EQ(wire.size(), static_cast<size_t>(core::proto::body_size(m)) + 7u);
    const std::vector<Message> got = feed_all(d, wire);
    ASSERT_EQ(got.size(), 1u) << static_cast<int>(m.type);
    expect_same(m, got[0]);
    EXPECT_EQ(d.last_frame_length(), wire.size() - 2);
  }
  const core::proto::DecoderCounters c = d.counters();
  EXPECT_TRUE(counters_equal(c, {11, 0, 0, 0, 0, 0, 0, 0}));
}

// Tests that a ScanBatch of every allowed size round-trips and the sizes outside 1..8 cannot be encoded.
TEST(Protocol, ScanBatchSizes) {
  core::proto::HostDecoder d;
  for (uint8_t n = 0; n <= 9; ++n) {
    Message m = make(MsgType::kScanBatch, n);
    m.scan_batch.count = n;
    for (uint8_t i = 0; i < 8; ++i) m.scan_batch.points[i] = {static_cast<uint16_t>(i * 450), 100, 0x50};
    const Bytes wire = frame_of(m);
    if (n < 1 || n > core::proto::kMaxScanBatchPoints) {
      EXPECT_TRUE(wire.empty()) << int(n);
      continue;
    }
    const std::vector<Message> got = feed_all(d, wire);
    ASSERT_EQ(got.size(), 1u);
    expect_same(m, got[0]);
  }
}

// Tests that the encoder refuses too small a buffer and unknown types.
TEST(Protocol, EncoderRefusals) {
  Message m = make(MsgType::kSetMode, 0);
  m.set_mode.mode = 1;
  uint8_t buf[64];
  EXPECT_EQ(core::proto::encode_frame(m, buf, 1 + 7 - 1), 0u);
  EXPECT_EQ(core::proto::encode_frame(m, buf, 1 + 7), 8u);
  EXPECT_EQ(core::proto::encode_frame(m, nullptr, 64), 0u);
  Message bad = make(static_cast<MsgType>(0x55), 0);
  EXPECT_EQ(core::proto::encode_frame(bad, buf, sizeof buf), 0u);
  EXPECT_EQ(core::proto::body_size(bad), -1);
  EXPECT_FALSE(core::proto::is_known_type(0x55));
  EXPECT_TRUE(core::proto::is_known_type(0x84));
}

// Tests each error class: crafted frames are counted in their own counter and dropped.
TEST(Protocol, EveryErrorClassCounted) {
  core::proto::HostDecoder d;
  Message out;
  auto feed = [&](const Bytes& bytes) {
    DecodeStatus last = DecodeStatus::kNone;
    for (uint8_t b : bytes) {
      const DecodeStatus s = d.feed(b, out);
      if (s != DecodeStatus::kNone) last = s;
    }
    return last;
  };
  // Truncated: the COBS code announces 4 data bytes, the delimiter comes after 2.
  EXPECT_EQ(feed({0x05, 0x01, 0x02, 0x00}), DecodeStatus::kTruncated);
  // Truncated: complete COBS but shorter than header + CRC.
  EXPECT_EQ(feed({0x04, 0x01, 0x04, 0x01, 0x00}), DecodeStatus::kTruncated);
  // CRC.
  EXPECT_EQ(feed(raw_frame({kV, 0x04, 0}, true)), DecodeStatus::kCrcError);
  // Oversized: a frame longer than the decoder's buffer (payload + CRC > kMaxFrameBytes).
  EXPECT_EQ(feed(raw_frame(Bytes(core::proto::kMaxFrameBytes - 1, 0x11))), DecodeStatus::kOversized);
  // Unknown type, good CRC.
  EXPECT_EQ(feed(raw_frame({kV, 0x55, 0})), DecodeStatus::kUnknownType);
  // Wrong version, good CRC: the previous version 1 too.
  EXPECT_EQ(feed(raw_frame({1, 0x04, 0})), DecodeStatus::kBadVersion);
  // Wrong length: SetMode with two body bytes; Heartbeat with one; ScanBatch count/length mismatch,
  // count 0, count 9, and no count at all.
  EXPECT_EQ(feed(raw_frame({kV, 0x03, 0, 1, 1})), DecodeStatus::kBadLength);
  EXPECT_EQ(feed(raw_frame({kV, 0x04, 0, 9})), DecodeStatus::kBadLength);
  EXPECT_EQ(feed(raw_frame({kV, 0x82, 0, 2, 1, 2, 3, 4, 5})), DecodeStatus::kBadLength);
  EXPECT_EQ(feed(raw_frame({kV, 0x82, 0, 0})), DecodeStatus::kBadLength);
  Bytes nine = {kV, 0x82, 0, 9};
  for (int i = 0; i < 45; ++i) nine.push_back(1);
  EXPECT_EQ(feed(raw_frame(nine)), DecodeStatus::kBadLength);
  EXPECT_EQ(feed(raw_frame({kV, 0x82, 0})), DecodeStatus::kBadLength);
  EXPECT_TRUE(counters_equal(d.counters(), {0, 2, 1, 1, 1, 1, 6, 0}));
  // A good frame still decodes afterwards.
  EXPECT_EQ(feed(raw_frame({kV, 0x04, 0})), DecodeStatus::kMessage);
  EXPECT_EQ(out.type, MsgType::kHeartbeat);
  EXPECT_EQ(d.counters().frames_ok, 1);
}

// Tests that the robot-side decoder takes the largest command and counts any longer frame as oversized,
// then resynchronises on the next delimiter.
TEST(Protocol, CommandDecoderCapacity) {
  core::proto::CommandDecoder d;
  EXPECT_EQ(d.capacity(), core::proto::kMaxCommandFrameBytes);
  Message gains = make(MsgType::kSetPidGains, 0);
  gains.set_pid_gains = {1, 2, 3};
  EXPECT_EQ(feed_all(d, frame_of(gains)).size(), 1u);
  Message tel = make(MsgType::kTelemetry, 1);
  tel.telemetry = sample_telemetry();
  EXPECT_TRUE(feed_all(d, frame_of(tel)).empty());
  EXPECT_EQ(d.counters().oversized, 1);
  const std::vector<Message> after = feed_all(d, frame_of(gains));
  ASSERT_EQ(after.size(), 1u);
  expect_same(gains, after[0]);
}

// Tests that empty frames (consecutive delimiters) are ignored, not counted as errors.
TEST(Protocol, EmptyFramesIgnored) {
  core::proto::HostDecoder d;
  Message hb = make(MsgType::kHeartbeat, 0);
  Bytes wire = {0, 0, 0};
  const Bytes f = frame_of(hb);
  wire.insert(wire.end(), f.begin(), f.end());
  wire.push_back(0);
  EXPECT_EQ(feed_all(d, wire).size(), 1u);
  EXPECT_TRUE(counters_equal(d.counters(), {1, 0, 0, 0, 0, 0, 0, 0}));
}

// Tests the sequence-gap counter: a missing seq number, and the wrap 255 → 0 as no gap.
TEST(Protocol, SequenceGaps) {
  core::proto::HostDecoder d;
  Bytes wire;
  for (int seq : {254, 255, 0, 1, 3, 4}) {
    const Bytes f = frame_of(make(MsgType::kHeartbeat, static_cast<uint8_t>(seq)));
    wire.insert(wire.end(), f.begin(), f.end());
  }
  EXPECT_EQ(feed_all(d, wire).size(), 6u);
  EXPECT_EQ(d.counters().seq_gaps, 1);
}

// Tests that a frame fed in pieces across calls (with other decoding paused in between) decodes once.
TEST(Protocol, FrameSplitAcrossFeedCalls) {
  Message m = make(MsgType::kTelemetry, 3);
  m.telemetry = sample_telemetry();
  const Bytes wire = frame_of(m);
  for (size_t cut = 1; cut < wire.size(); cut += 7) {
    core::proto::HostDecoder d;
    const std::vector<Message> first = feed_all(d, Bytes(wire.begin(), wire.begin() + cut));
    EXPECT_TRUE(first.empty());
    const std::vector<Message> second = feed_all(d, Bytes(wire.begin() + cut, wire.end()));
    ASSERT_EQ(second.size(), 1u) << cut;
    expect_same(m, second[0]);
  }
}

// Tests that random garbage (fixed seed) never breaks the decoder, that it counts errors, and that
// valid frames after garbage decode once a delimiter has passed.
TEST(Protocol, GarbageThenValidFrames) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> byte(0, 255);
  core::proto::HostDecoder host;
  core::proto::CommandDecoder robot;
  const std::vector<Message> msgs = one_of_each();
  size_t delivered = 0;
  for (int round = 0; round < 200; ++round) {
    Bytes wire;
    const int n = 1 + static_cast<int>(rng() % 400);
    for (int i = 0; i < n; ++i) wire.push_back(static_cast<uint8_t>(byte(rng)));
    wire.push_back(0);  // the sender's resynchronising delimiter
    const Message& m = msgs[round % msgs.size()];
    const Bytes f = frame_of(m);
    wire.insert(wire.end(), f.begin(), f.end());
    std::vector<Message> got = feed_all(host, wire);
    ASSERT_FALSE(got.empty()) << round;
    expect_same(m, got.back());  // garbage may contain a lucky valid frame, but ours is last
    delivered += got.size();
    feed_all(robot, wire);
  }
  const core::proto::DecoderCounters c = host.counters();
  EXPECT_GE(c.frames_ok, 200);
  EXPECT_EQ(c.frames_ok, delivered);
  EXPECT_GT(c.truncated + c.crc_errors + c.oversized, 100);
  EXPECT_GE(robot.counters().oversized, 1);
}

// Tests that without a delimiter after garbage the next frame is lost (merged) but the one after decodes.
TEST(Protocol, GarbageWithoutDelimiterCostsOneFrame) {
  core::proto::HostDecoder d;
  Bytes wire = {0x07, 0x33, 0x44};  // partial garbage, no zero
  Message a = make(MsgType::kHeartbeat, 0);
  Message b = make(MsgType::kSetMode, 1);
  b.set_mode.mode = 3;
  for (const Message* m : {&a, &b}) {
    const Bytes f = frame_of(*m);
    wire.insert(wire.end(), f.begin(), f.end());
  }
  const std::vector<Message> got = feed_all(d, wire);
  ASSERT_EQ(got.size(), 1u);
  expect_same(b, got[0]);
  EXPECT_EQ(d.counters().frames_ok + d.counters().truncated + d.counters().crc_errors, 2);
}

// Tests fixed-point conversion: rounding to nearest (half away from zero), saturation, NaN.
TEST(Protocol, FixedPoint) {
  EXPECT_EQ(core::proto::to_fixed_i16(1.234f, 100.0f), 123);
  EXPECT_EQ(core::proto::to_fixed_i16(1.235f, 1000.0f), 1235);
  EXPECT_EQ(core::proto::to_fixed_i16(-0.0051f, 1000.0f), -5);
  EXPECT_EQ(core::proto::to_fixed_i16(0.5f, 1.0f), 1);
  EXPECT_EQ(core::proto::to_fixed_i16(-0.5f, 1.0f), -1);
  EXPECT_EQ(core::proto::to_fixed_i16(400.0f, 100.0f), 32767);
  EXPECT_EQ(core::proto::to_fixed_i16(-400.0f, 100.0f), -32767);
  EXPECT_EQ(core::proto::to_fixed_i16(NAN, 100.0f), core::proto::kNotAvailableI16);
  EXPECT_EQ(core::proto::to_fixed_i16(INFINITY, 1.0f), core::proto::kNotAvailableI16);
  EXPECT_EQ(core::proto::to_fixed_i16(-INFINITY, 1.0f), core::proto::kNotAvailableI16);
  EXPECT_EQ(core::proto::to_fixed_i16(3e38f, 10.0f), core::proto::kNotAvailableI16);  // the product overflows
}

// Tests the rounding edges: the float just below a half rounds down (adding 0.5 in float would round it up
// to the next integer), exact halves go away from zero, the saturation boundary, zeros and subnormals.
TEST(Protocol, FixedPointEdges) {
  const float below_half = std::nextafter(0.5f, 0.0f);  // 0.49999997
  EXPECT_EQ(core::proto::to_fixed_i16(below_half, 1.0f), 0);
  EXPECT_EQ(core::proto::to_fixed_i16(-below_half, 1.0f), 0);
  EXPECT_EQ(core::proto::to_fixed_i16(std::nextafter(1.5f, 0.0f), 1.0f), 1);
  EXPECT_EQ(core::proto::to_fixed_i16(2.5f, 1.0f), 3);
  EXPECT_EQ(core::proto::to_fixed_i16(-2.5f, 1.0f), -3);
  EXPECT_EQ(core::proto::to_fixed_i16(32766.5f, 1.0f), 32767);
  EXPECT_EQ(core::proto::to_fixed_i16(std::nextafter(32766.5f, 0.0f), 1.0f), 32766);
  EXPECT_EQ(core::proto::to_fixed_i16(-32766.4f, 1.0f), -32766);
  EXPECT_EQ(core::proto::to_fixed_i16(32767.0f, 1.0f), 32767);
  EXPECT_EQ(core::proto::to_fixed_i16(-1e9f, 1.0f), -32767);
  EXPECT_EQ(core::proto::to_fixed_i16(0.0f, 1.0f), 0);
  EXPECT_EQ(core::proto::to_fixed_i16(-0.0f, 1.0f), 0);
  EXPECT_EQ(core::proto::to_fixed_i16(1e-45f, 1.0f), 0);  // subnormal
}

// Tests to_fixed_i16 on arbitrary floats against a double-precision reference: the float product,
// rounded half away from zero (std::round), clamped to ±32767; non-finite → kNotAvailableI16.
RC_GTEST_PROP(Protocol, FixedPointMatchesReference, (uint32_t bits, uint8_t scale_pick)) {
  float x;
  std::memcpy(&x, &bits, sizeof x);
  const float scales[4] = {1.0f, 100.0f, 1000.0f, 0.001f};
  const float scale = scales[scale_pick % 4];
  const float v = x * scale;
  int expected;
  if (!std::isfinite(v)) {
    expected = core::proto::kNotAvailableI16;
  } else {
    const double r = std::round(static_cast<double>(v));
    expected = static_cast<int>(r > 32767.0 ? 32767.0 : (r < -32767.0 ? -32767.0 : r));
  }
  RC_ASSERT(static_cast<int>(core::proto::to_fixed_i16(x, scale)) == expected);
}

// Tests the same on values spread over the interesting range (random bits rarely land in ±32767).
RC_GTEST_PROP(Protocol, FixedPointMatchesReferenceInRange, (int32_t whole, uint16_t frac)) {
  const float x = static_cast<float>(whole % 40000) + static_cast<float>(frac) / 65536.0f;
  const double r = std::round(static_cast<double>(x));
  const int expected = static_cast<int>(r > 32767.0 ? 32767.0 : (r < -32767.0 ? -32767.0 : r));
  RC_ASSERT(static_cast<int>(core::proto::to_fixed_i16(x, 1.0f)) == expected);
}

// Tests that any bytes fed to the decoder give a consistent count: each completed non-empty frame is
// exactly one of delivered or one error class.
RC_GTEST_PROP(Protocol, ArbitraryBytesAreAccounted, (const std::vector<uint8_t>& bytes)) {
  core::proto::HostDecoder d;
  size_t delivered = 0;
  size_t statuses = 0;
  for (uint8_t b : bytes) {
    Message m;
    const DecodeStatus s = d.feed(b, m);
    if (s == DecodeStatus::kMessage) ++delivered;
    if (s != DecodeStatus::kNone) ++statuses;
  }
  const core::proto::DecoderCounters& c = d.counters();
  RC_ASSERT(c.frames_ok == delivered);
  const size_t errors = static_cast<size_t>(c.truncated) + c.crc_errors + c.oversized + c.unknown_type +
                        c.bad_version + c.bad_length;
  RC_ASSERT(c.frames_ok + errors == statuses);
}

// Tests that any SetWheelSpeeds/SetTwist/Telemetry-sized message with random field bytes round-trips.
RC_GTEST_PROP(Protocol, RandomBodiesRoundTrip, ()) {
  const std::vector<MsgType> types = {MsgType::kSetWheelSpeeds, MsgType::kSetTwist,   MsgType::kSetPidGains,
                                      MsgType::kTelemetry,      MsgType::kFaultEvent, MsgType::kAck};
  Message m = make(*rc::gen::elementOf(types), *rc::gen::arbitrary<uint8_t>());
  const int16_t body = core::proto::body_size(m);
  RC_ASSERT(body > 0);
  const std::vector<uint8_t> raw = *rc::gen::container<std::vector<uint8_t>>(static_cast<size_t>(body),
                                                                             rc::gen::arbitrary<uint8_t>());
  Bytes payload = {kV, static_cast<uint8_t>(m.type), m.seq};
  payload.insert(payload.end(), raw.begin(), raw.end());
  core::proto::HostDecoder d;
  const std::vector<Message> got = feed_all(d, raw_frame(payload));
  RC_ASSERT(got.size() == 1u);
  // Re-encoding the decoded message reproduces the received bytes exactly.
  RC_ASSERT(frame_of(got[0]) == raw_frame(payload));
}

}  // namespace
