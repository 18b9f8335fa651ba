#include "core/protocol.h"

#include <string.h>

#include "core/cobs.h"
#include "core/crc.h"

namespace core {
namespace proto {

namespace {

#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the memcpy codec needs a little-endian machine");
#else
#error "protocol.cpp: unknown byte order (the memcpy codec needs a little-endian machine)"
#endif

// No padding before the last field: its offset + size equals the body size (the sum of the field sizes).
static_assert(offsetof(SetWheelSpeeds, right_crad_s) + 2 == kBodySetWheelSpeeds, "SetWheelSpeeds layout");
static_assert(offsetof(SetTwist, omega_mrad_s) + 2 == kBodySetTwist, "SetTwist layout");
static_assert(sizeof(SetMode) == kBodySetMode, "SetMode layout");
static_assert(offsetof(SetPidGains, kd_mv_per_radps2) + 2 == kBodySetPidGains, "SetPidGains layout");
static_assert(offsetof(ScanControl, run) + 1 == kBodyScanControl, "ScanControl layout");
static_assert(sizeof(ClearFaults) == kBodyClearFaults, "ClearFaults layout");
static_assert(sizeof(DecoderCounters) == 16 && offsetof(DecoderCounters, seq_gaps) == 14, "DecoderCounters layout");
static_assert(offsetof(Telemetry, reset_flags) + 1 == kBodyTelemetry, "Telemetry layout");
static_assert(offsetof(ScanPointWire, status_flags) + 1 == kBodyScanPoint, "ScanPointWire layout");
static_assert(offsetof(FaultEvent, latched) + 2 == kBodyFaultEvent, "FaultEvent layout");
static_assert(sizeof(Ack) == kBodyAck, "Ack layout");

// Fixed body size of a type; -1 for unknown types, -2 for the variable-length ScanBatch.
int16_t fixed_body_size(uint8_t type) {
  switch (static_cast<MsgType>(type)) {
    case MsgType::kSetWheelSpeeds: return kBodySetWheelSpeeds;
    case MsgType::kSetTwist: return kBodySetTwist;
    case MsgType::kSetMode: return kBodySetMode;
    case MsgType::kHeartbeat: return kBodyHeartbeat;
    case MsgType::kSetPidGains: return kBodySetPidGains;
    case MsgType::kScanControl: return kBodyScanControl;
    case MsgType::kClearFaults: return kBodyClearFaults;
    case MsgType::kTelemetry: return kBodyTelemetry;
    case MsgType::kScanBatch: return -2;
    case MsgType::kFaultEvent: return kBodyFaultEvent;
    case MsgType::kAck: return kBodyAck;
  }
  return -1;
}

// The union member that holds a fixed-layout body of type t (all members share one address).
uint8_t* fixed_body(Message& m) {
  switch (m.type) {
    case MsgType::kSetWheelSpeeds: return reinterpret_cast<uint8_t*>(&m.set_wheel_speeds);
    case MsgType::kSetTwist: return reinterpret_cast<uint8_t*>(&m.set_twist);
    case MsgType::kSetMode: return reinterpret_cast<uint8_t*>(&m.set_mode);
    case MsgType::kSetPidGains: return reinterpret_cast<uint8_t*>(&m.set_pid_gains);
    case MsgType::kScanControl: return reinterpret_cast<uint8_t*>(&m.scan_control);
    case MsgType::kClearFaults: return reinterpret_cast<uint8_t*>(&m.clear_faults);
    case MsgType::kTelemetry: return reinterpret_cast<uint8_t*>(&m.telemetry);
    case MsgType::kFaultEvent: return reinterpret_cast<uint8_t*>(&m.fault_event);
    case MsgType::kAck: return reinterpret_cast<uint8_t*>(&m.ack);
    case MsgType::kHeartbeat:
    case MsgType::kScanBatch: break;
  }
  return nullptr;
}

void write_body(uint8_t* p, const Message& m, size_t body) {
  if (m.type == MsgType::kScanBatch) {  // points have a 5-byte wire stride, but may be padded in memory
    *p++ = m.scan_batch.count;
    for (uint8_t i = 0; i < m.scan_batch.count; ++i, p += kBodyScanPoint) {
      memcpy(p, &m.scan_batch.points[i], kBodyScanPoint);
    }
    return;
  }
  const uint8_t* src = fixed_body(const_cast<Message&>(m));
  if (src != nullptr) memcpy(p, src, body);
}

// Reads a body whose length has been checked against the type.
void read_body(const uint8_t* p, Message& m, size_t body) {
  if (m.type == MsgType::kScanBatch) {
    m.scan_batch.count = *p++;
    for (uint8_t i = 0; i < m.scan_batch.count; ++i, p += kBodyScanPoint) {
      memcpy(&m.scan_batch.points[i], p, kBodyScanPoint);
    }
    return;
  }
  uint8_t* dst = fixed_body(m);
  if (dst != nullptr) memcpy(dst, p, body);
}

}  // namespace

bool is_known_type(uint8_t type) { return fixed_body_size(type) != -1; }

int16_t body_size(const Message& m) {
  const int16_t fixed = fixed_body_size(static_cast<uint8_t>(m.type));
  if (fixed != -2) return fixed;
  const uint8_t n = m.scan_batch.count;
  if (n < 1 || n > kMaxScanBatchPoints) return -1;
  return scan_batch_body(n);
}

size_t encode_frame(const Message& m, uint8_t* dst, size_t cap) {
  const int16_t body = body_size(m);
  if (body < 0) return 0;
  const size_t raw = kHeaderBytes + static_cast<size_t>(body) + kCrcBytes;  // ≤ kMaxFrameBytes < 254
  const size_t total = cobs_max_encoded_size(raw) + 1;
  if (dst == nullptr || cap < total) return 0;
  // Payload and CRC go one byte in, then COBS encodes them in place (allowed for dst == src − 1, n ≤ 254).
  uint8_t* payload = dst + 1;
  payload[0] = kProtocolVersion;
  payload[1] = static_cast<uint8_t>(m.type);
  payload[2] = m.seq;
  write_body(payload + kHeaderBytes, m, static_cast<size_t>(body));
  const uint16_t crc = crc16_ccitt(payload, raw - kCrcBytes);
  payload[raw - 2] = static_cast<uint8_t>(crc);
  payload[raw - 1] = static_cast<uint8_t>(crc >> 8);
  const size_t encoded = cobs_encode(payload, raw, dst, cap - 1);
  dst[encoded] = 0;
  return encoded + 1;
}

DecodeStatus decode_payload(const uint8_t* frame, size_t n, Message& out) {
  if (frame == nullptr || n < static_cast<size_t>(kHeaderBytes + kCrcBytes)) return DecodeStatus::kTruncated;
  const size_t body_n = n - kHeaderBytes - kCrcBytes;
  const uint16_t crc_rx = static_cast<uint16_t>(frame[n - 2] | (static_cast<uint16_t>(frame[n - 1]) << 8));
  if (crc16_ccitt(frame, n - kCrcBytes) != crc_rx) return DecodeStatus::kCrcError;
  if (frame[0] != kProtocolVersion) return DecodeStatus::kBadVersion;
  const int16_t fixed = fixed_body_size(frame[1]);
  if (fixed == -1) return DecodeStatus::kUnknownType;
  if (fixed == -2) {  // ScanBatch: count byte, then count points
    if (body_n < 1) return DecodeStatus::kBadLength;
    const uint8_t count = frame[kHeaderBytes];
    if (count < 1 || count > kMaxScanBatchPoints || body_n != scan_batch_body(count)) {
      return DecodeStatus::kBadLength;
    }
  } else if (body_n != static_cast<size_t>(fixed)) {
    return DecodeStatus::kBadLength;
  }
  out.type = static_cast<MsgType>(frame[1]);
  out.seq = frame[2];
  read_body(frame + kHeaderBytes, out, body_n);
  return DecodeStatus::kMessage;
}

FrameDecoderBase::FrameDecoderBase(uint8_t* buf, uint8_t cap) : buf_(buf), cap_(cap) {}

void FrameDecoderBase::reset_frame() {
  len_ = 0;
  remaining_ = 0;
  zero_pending_ = false;
  skipping_ = false;
  started_ = false;
}

bool FrameDecoderBase::push(uint8_t b) {
  if (len_ >= cap_) return false;
  buf_[len_++] = b;
  return true;
}

DecodeStatus FrameDecoderBase::feed(uint8_t byte, Message& out) {
  if (byte == 0) {
    const bool was_skipping = skipping_;
    const bool started = started_;
    DecodeStatus s = DecodeStatus::kNone;
    if (!was_skipping && started) {
      if (remaining_ != 0) {
        ++counters_.truncated;
        s = DecodeStatus::kTruncated;
      } else {
        s = finish_frame(out);
      }
    }
    reset_frame();
    return s;
  }
  if (skipping_) return DecodeStatus::kNone;
  started_ = true;
  bool ok = true;
  if (remaining_ == 0) {  // a code byte
    if (zero_pending_) ok = push(0);
    zero_pending_ = byte != 0xFF;
    remaining_ = static_cast<uint8_t>(byte - 1);
  } else {
    ok = push(byte);
    --remaining_;
  }
  if (!ok) {
    ++counters_.oversized;
    skipping_ = true;
    return DecodeStatus::kOversized;
  }
  return DecodeStatus::kNone;
}

DecodeStatus FrameDecoderBase::finish_frame(Message& out) {
  // decode_payload writes out only when every check has passed.
  const DecodeStatus s = decode_payload(buf_, len_, out);
  switch (s) {
    case DecodeStatus::kMessage:
      ++counters_.frames_ok;
      if (have_seq_ && out.seq != static_cast<uint8_t>(last_seq_ + 1)) ++counters_.seq_gaps;
      have_seq_ = true;
      last_seq_ = out.seq;
      last_len_ = len_;
      break;
    case DecodeStatus::kTruncated: ++counters_.truncated; break;
    case DecodeStatus::kCrcError: ++counters_.crc_errors; break;
    case DecodeStatus::kUnknownType: ++counters_.unknown_type; break;
    case DecodeStatus::kBadVersion: ++counters_.bad_version; break;
    case DecodeStatus::kBadLength: ++counters_.bad_length; break;
    case DecodeStatus::kNone:
    case DecodeStatus::kOversized: break;
  }
  return s;
}

int16_t to_fixed_i16(real x, real scale) {
  // Float comparisons and additions are library calls on the AVR; on IEEE-754 bits the magnitude tests are
  // integer compares, and doubling is an exponent increment. Rounding uses round(|v|) = (trunc(2|v|) + 1) / 2,
  // exact for every float (|v| + 0.5 would round once more, e.g. 0.49999997 + 0.5 → 1).
  const real v = x * scale;
  uint32_t bits;
  memcpy(&bits, &v, sizeof bits);
  const uint32_t mag = bits & 0x7FFFFFFFu;
  const bool negative = bits != mag;
  if (mag >= 0x7F800000u) return kNotAvailableI16;      // infinity or NaN
  if (mag >= 0x46FFFE00u) return negative ? -32767 : 32767;  // |v| ≥ 32767.0f
  if (mag < 0x3F000000u) return 0;                        // |v| < 0.5 (also subnormal: no exponent to bump)
  const uint32_t twice_bits = mag + 0x00800000u;          // 2|v|, exact: normal and far from overflow
  real twice;
  memcpy(&twice, &twice_bits, sizeof twice);
  const uint16_t r = static_cast<uint16_t>((static_cast<uint16_t>(twice) + 1u) >> 1);  // 2|v| < 65534
  return static_cast<int16_t>(negative ? -static_cast<int16_t>(r) : static_cast<int16_t>(r));
}

}  // namespace proto
}  // namespace core
