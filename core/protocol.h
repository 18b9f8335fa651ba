#pragma once
/// \file protocol.h
/// The serial protocol between the robot (Arduino Uno, core::Controller) and the companion computer or the
/// host simulator: framed, versioned, checksummed binary messages. docs/protocol.md documents every byte.
///
/// A frame on the wire is COBS(payload ‖ crc16_le) followed by one 0x00 delimiter, where
///   payload = version (1 B) ‖ type (1 B) ‖ seq (1 B) ‖ body (type-dependent, little-endian),
///   crc16   = CRC-16/CCITT-FALSE over the payload (core/crc.h), sent low byte first.
/// Physical quantities are fixed-point integers; each field's name says its unit and scale
/// (speed_crad_s = hundredths of rad/s). Unless a field says otherwise, int16 fields saturate at ±32767
/// and −32768 (kNotAvailableI16) means "not available".
///
/// Every message struct lists its fields in wire order with natural alignment, so that it has no padding
/// before its last field (protocol.cpp proves it with static_asserts): on a little-endian machine (AVR,
/// x86, ARM) a body is then the struct's leading bytes and the codec is a memcpy — small on the Uno's
/// flash. Field values are plain integers, so any byte pattern is a valid struct.
///
/// Both ends use the same code: encode_frame() writes a frame into a caller buffer; FrameDecoder is fed
/// byte by byte (e.g. from the UART loop) and never trusts its input: malformed frames are counted by
/// class and dropped, and it resynchronises on the next 0x00.
///
/// This header is the whole wire contract — modes, fault and status bits, reset flags and every message —
/// so that a companion decodes the robot without including core/controller.h (which re-exports the bits
/// under core:: for the controller's own code).
#include "core/types.h"

namespace core {
namespace proto {

/// Version byte of every frame; a receiver drops frames of any other version (counted as bad_version).
/// 2: Telemetry gained reset_flags (83-byte body). 1: the first release (82-byte Telemetry).
constexpr uint8_t kProtocolVersion = 2;
/// Header bytes before the body: version, type, seq.
constexpr uint8_t kHeaderBytes = 3;
/// CRC bytes after the body.
constexpr uint8_t kCrcBytes = 2;
/// int16 sentinel for "not measured / not available".
constexpr int16_t kNotAvailableI16 = -32768;
/// Points per ScanBatch message at most.
constexpr uint8_t kMaxScanBatchPoints = 8;

/// Message types. 0x01..0x7F travel down (companion → robot), 0x80..0xFF up (robot → companion).
enum class MsgType : uint8_t {
  kSetWheelSpeeds = 0x01,  ///< wheel-speed setpoints (AUTO)
  kSetTwist = 0x02,        ///< body-twist setpoint (AUTO)
  kSetMode = 0x03,         ///< MANUAL / AUTO / HOLD
  kHeartbeat = 0x04,       ///< keeps the AUTO link alive without changing anything
  kSetPidGains = 0x05,     ///< wheel-speed PID gains (both sides)
  kScanControl = 0x06,     ///< start/stop the range scan, step period
  kClearFaults = 0x07,     ///< clears latched faults whose condition has gone
  kTelemetry = 0x81,       ///< periodic state
  kScanBatch = 0x82,       ///< range-scan points
  kFaultEvent = 0x83,      ///< a fault has just been raised
  kAck = 0x84,             ///< answer to a command
};

/// Operating mode of the controller.
enum class Mode : uint8_t {
  kBoot = 0,    ///< after reset: motors coast until a valid SetMode arrives (cannot be requested)
  kManual = 1,  ///< the paper's joystick drives (armed once the stick has been centred)
  kAuto = 2,    ///< setpoints from the companion; 500 ms without a command → HOLD
  kHold = 3,    ///< stopped: a side still turning is braked, then each side holds its position
};

/// Fault bits of Telemetry.faults_active / faults_latched, FaultEvent and ClearFaults.mask. "Condition"
/// faults are active while their cause is present; "event" faults are only latched. All stay latched until
/// ClearFaults.
enum FaultBit : uint16_t {
  kFaultCommandTimeout = 1u << 0,      ///< event: AUTO without a valid command for command_timeout_ms → HOLD
  kFaultTilt = 1u << 1,                ///< condition: inclination beyond tilt_limit_rad → HOLD; blocks MANUAL/AUTO
  kFaultStallLeft = 1u << 2,           ///< event: left side stalled; off (coast) until cleared (or, in
                                       ///< MANUAL, until the joystick is centred)
  kFaultStallRight = 1u << 3,          ///< event: right side stalled; same
  kFaultImuInvalid = 1u << 4,          ///< condition: IMU reports invalid, or a reading is NaN/infinite
  kFaultImuStuck = 1u << 5,            ///< condition: IMU readings bit-identical for imu_stuck_ms
  kFaultRangeTimeout = 1u << 6,        ///< condition: no range reading within range_timeout_ms of a step
  kFaultGasAdcRange = 1u << 7,         ///< condition: a gas ADC reading outside [gas_adc_min, gas_adc_max]
  kFaultEncoderJump = 1u << 8,         ///< event: an encoder moved faster than encoder_max_radps (sample ignored)
  kFaultLoopOverrun = 1u << 9,         ///< event: a step came more than loop_overrun_us after the previous one
  kFaultTemperatureInvalid = 1u << 10, ///< condition: temperature reading invalid or not finite
  kFaultReset = 1u << 14,              ///< event: the controller (re)started — the companion sees a reboot
  kFaultConfig = 1u << 15,             ///< condition: the controller's parameters are invalid; it stays in BOOT
};

/// Status bits of Telemetry.status.
enum StatusBit : uint8_t {
  kStatusManualArmed = 1u << 0,  ///< MANUAL and the joystick has been seen centred: it drives
  kStatusScanning = 1u << 1,     ///< the range scan is running
  kStatusConsole = 1u << 2,      ///< console (text) output instead of binary frames
  kStatusClosedLoop = 1u << 3,   ///< the wheels are under PID speed control now
  kStatusLoopOk = 1u << 4,       ///< the last step was healthy (loop_ok)
  kStatusActiveBraking = 1u << 5, ///< HOLD: a side is being braked against its motion
  kStatusLinkSlowdown = 1u << 6,  ///< AUTO: no command for link_slowdown_ms, slowing down before the timeout
  kStatusCurrentLimit = 1u << 7,  ///< a side's command was cut to keep its bridge's current under the limit
};

/// Result codes of an Ack.
enum class AckResult : uint8_t {
  kOk = 0,           ///< done (setpoints beyond the limits are clamped and still kOk)
  kBadValue = 1,     ///< a field is out of its documented range; nothing changed
  kRefused = 2,      ///< not allowed now (wrong mode, or a blocking fault is latched)
  kStillActive = 3,  ///< ClearFaults: some requested faults are still present and stay latched
};

// ---------------------------------------------------------------------------------------------
// Commands (down)

/// Wheel-speed setpoints of the left and right side, + = forward. Range ±327.67 rad/s; the controller
/// clamps to its max_wheel_speed_radps. Accepted in AUTO only.
struct SetWheelSpeeds {
  int16_t left_crad_s;   ///< left side (0.01 rad/s)
  int16_t right_crad_s;  ///< right side (0.01 rad/s)
};

/// Body-twist setpoint, converted with diff_drive_inverse. Accepted in AUTO only.
struct SetTwist {
  int16_t v_mm_s;        ///< forward speed (mm/s), ±32.767 m/s
  int16_t omega_mrad_s;  ///< yaw rate (mrad/s), + = counter-clockwise (left), ±32.767 rad/s
};

/// Requests a mode (1..3 as Mode; 0 and others are kBadValue).
struct SetMode {
  uint8_t mode;  ///< Mode value
};

/// Wheel-speed PID gains applied to both sides, bumpless. PID output is the motor voltage (V), error in rad/s.
struct SetPidGains {
  uint16_t kp_mv_per_radps;   ///< Kp (mV per rad/s), 0..65.535 V/(rad/s)
  uint16_t ki_mv_per_rad;     ///< Ki (mV per rad/s per s, i.e. mV per rad)
  uint16_t kd_mv_per_radps2;  ///< Kd (mV per rad/s²)
};

/// Longest ScanControl.step_period_ms (ms).
constexpr uint16_t kMaxScanStepPeriodMs = 10000;

/// Starts or stops the range scan.
struct ScanControl {
  uint16_t step_period_ms;  ///< time between stepper steps (ms), 1..10000; 0 = keep the current period
  uint8_t run;              ///< 0 = stop, 1 = start (others: kBadValue)
};

/// Clears the latched faults in mask whose condition is no longer active.
struct ClearFaults {
  uint16_t mask;  ///< FaultBit bits to clear
};

// ---------------------------------------------------------------------------------------------
// Messages up

/// Decoder counters (see FrameDecoder), all wrapping uint16.
struct DecoderCounters {
  uint16_t frames_ok;     ///< frames decoded and delivered
  uint16_t truncated;     ///< ended before the COBS block or the minimum frame (header + CRC) was complete
  uint16_t crc_errors;    ///< CRC mismatch
  uint16_t oversized;     ///< longer than the decoder's buffer; skipped up to the next 0x00
  uint16_t unknown_type;  ///< CRC fine, type not defined
  uint16_t bad_version;   ///< CRC fine, version ≠ kProtocolVersion
  uint16_t bad_length;    ///< CRC fine, body length wrong for the type
  uint16_t seq_gaps;      ///< good frames whose seq was not the previous good frame's seq + 1
};

/// Periodic telemetry (default 20 Hz). Index 0 = left side, 1 = right side.
struct Telemetry {
  uint32_t time_ms;                  ///< controller uptime (ms), wraps after 49.7 days
  int16_t wheel_speed_crad_s[2];     ///< measured wheel speed (0.01 rad/s), + = forward
  int16_t wheel_setpoint_crad_s[2];  ///< wheel-speed setpoint in closed-loop modes (0.01 rad/s), else 0
  int16_t duty[2];                   ///< applied signed command −255..255 (+ = forward, 0 = coast or brake)
  int16_t current_ma[2];             ///< motor current (mA), kNotAvailableI16 when not measured
  int32_t encoder_counts[2];         ///< cumulative encoder counts as read (-)
  int16_t odom_dx_mm;                ///< pose increment since the previous Telemetry, x in the previous body frame (mm)
  int16_t odom_dy_mm;                ///< same, y (mm)
  int16_t odom_dyaw_mrad;            ///< yaw increment (mrad), + = counter-clockwise
  int16_t gyro_z_mrad_s;             ///< IMU yaw rate (mrad/s), mean over the ticks since the last Telemetry; kNotAvailableI16 when the IMU is invalid
  int16_t accel_mm_s2[3];            ///< IMU specific force x, y, z (mm/s²), kNotAvailableI16 when invalid
  uint16_t tilt_mrad;                ///< inclination from vertical (mrad), 0..3142; 0xFFFF when unknown
  uint16_t gas_adc[2];               ///< gas sensor ADC counts (0..1023)
  uint32_t geiger_counts;            ///< cumulative Geiger pulses (-), wraps
  int16_t temperature_cdeg_c;        ///< temperature (0.01 °C), kNotAvailableI16 when invalid
  uint8_t mode;                      ///< Mode
  uint8_t status;                    ///< StatusBit flags
  uint16_t faults_active;            ///< fault conditions present now (FaultBit)
  uint16_t faults_latched;           ///< faults raised since last cleared (FaultBit)
  uint16_t loop_period_us_max;       ///< longest interval between controller steps since the last Telemetry (µs)
  uint16_t loop_exec_us_max;         ///< longest loop execution time the firmware reported since the last one (µs)
  DecoderCounters rx;                ///< the robot's command-decoder counters
  uint16_t tx_dropped;               ///< messages or scan points the robot could not send (queue full), wrapping
  uint8_t reset_flags;               ///< why the robot's MCU last started: ResetFlag bits (MCUSR), 0 = unknown
};

/// Telemetry.reset_flags: the ATmega328P's MCUSR bits as captured at reset (several may be set, e.g. power-on
/// together with brown-out). All zero when unknown (a bootloader cleared MCUSR, or a host run).
enum ResetFlag : uint8_t {
  kResetPowerOn = 1u << 0,   ///< PORF: power-on
  kResetExternal = 1u << 1,  ///< EXTRF: reset pin (button, or the USB-serial DTR auto-reset)
  kResetBrownOut = 1u << 2,  ///< BORF: the supply dipped below the brown-out level
  kResetWatchdog = 1u << 3,  ///< WDRF: the watchdog expired (the loop stopped kicking it)
};
/// The bits of ResetFlag; others are never sent.
constexpr uint8_t kResetFlagsMask = 0x0F;

/// One scan point. status_flags: bits 0..3 = VL53L0X RangeStatus (15 = no reading, sensor timeout),
/// bit 4 = valid point (kScanFlagValid), bit 5 = first point of a revolution (kScanFlagRevStart),
/// bit 6 = angle referenced to the index magnet (kScanFlagAligned).
struct ScanPointWire {
  uint16_t angle_cdeg;   ///< scanner angle from the index (0.01°), 0..35999, in the stepper's direction
  uint16_t range_mm;     ///< range (mm), clamped to the scanner's maximum; 0xFFFF for an invalid point
  uint8_t status_flags;  ///< see above
};
constexpr uint8_t kScanStatusMask = 0x0F;
constexpr uint8_t kScanStatusTimeout = 0x0F;
constexpr uint8_t kScanFlagValid = 0x10;
constexpr uint8_t kScanFlagRevStart = 0x20;
constexpr uint8_t kScanFlagAligned = 0x40;

/// A batch of 1..kMaxScanBatchPoints scan points in the order measured.
struct ScanBatch {
  uint8_t count;                               ///< points used, 1..kMaxScanBatchPoints
  ScanPointWire points[kMaxScanBatchPoints];   ///< points[0..count)
};

/// Sent when fault bits are newly raised (FaultBit values).
struct FaultEvent {
  uint32_t time_ms;    ///< controller uptime (ms)
  uint16_t raised;     ///< bits raised since the previous FaultEvent
  uint16_t active;     ///< conditions present now
  uint16_t latched;    ///< latched now
};

/// The answer to a command.
struct Ack {
  uint8_t acked_type;  ///< MsgType of the command
  uint8_t acked_seq;   ///< its seq
  uint8_t result;      ///< AckResult
};

/// Any message. `type` selects the union member; `seq` is the sender's frame counter (wraps).
struct Message {
  MsgType type;
  uint8_t seq;
  union {
    SetWheelSpeeds set_wheel_speeds;
    SetTwist set_twist;
    SetMode set_mode;
    SetPidGains set_pid_gains;
    ScanControl scan_control;
    ClearFaults clear_faults;
    Telemetry telemetry;
    ScanBatch scan_batch;
    FaultEvent fault_event;
    Ack ack;
  };
};

/// Body sizes on the wire (bytes).
constexpr uint8_t kBodySetWheelSpeeds = 4;
constexpr uint8_t kBodySetTwist = 4;
constexpr uint8_t kBodySetMode = 1;
constexpr uint8_t kBodyHeartbeat = 0;
constexpr uint8_t kBodySetPidGains = 6;
constexpr uint8_t kBodyScanControl = 3;
constexpr uint8_t kBodyClearFaults = 2;
constexpr uint8_t kBodyTelemetry = 83;
constexpr uint8_t kBodyScanPoint = 5;
constexpr uint8_t kBodyFaultEvent = 10;
constexpr uint8_t kBodyAck = 3;
constexpr uint8_t scan_batch_body(uint8_t count) { return static_cast<uint8_t>(1 + kBodyScanPoint * count); }

/// Largest payload + CRC of a command (down), which bounds the robot's decoder buffer.
constexpr uint8_t kMaxCommandFrameBytes = kHeaderBytes + kBodySetPidGains + kCrcBytes;
/// Largest payload + CRC of any message (the Telemetry).
constexpr uint8_t kMaxFrameBytes = kHeaderBytes + kBodyTelemetry + kCrcBytes;
/// Largest encoded frame on the wire: COBS of kMaxFrameBytes (+1, as it is < 254) plus the delimiter.
constexpr uint8_t kMaxWireBytes = kMaxFrameBytes + 2;

/// True for types defined above.
bool is_known_type(uint8_t type);
/// True for command (downlink) types.
constexpr bool is_command_type(MsgType t) { return static_cast<uint8_t>(t) < 0x80; }

/// Body size (bytes) of a message, or −1 when it cannot be encoded (unknown type, ScanBatch count not in
/// 1..kMaxScanBatchPoints).
int16_t body_size(const Message& m);

/// Encodes m as one complete frame (COBS + trailing 0x00) into dst (capacity cap) using the protocol
/// version kProtocolVersion, and returns the bytes written. Returns 0, writing nothing useful, when m cannot
/// be encoded (see body_size) or cap is too small (body + 7 bytes are needed; kMaxWireBytes always suffices).
size_t encode_frame(const Message& m, uint8_t* dst, size_t cap);

/// What decoding a frame gave. Each error has its own DecoderCounters field.
enum class DecodeStatus : uint8_t {
  kNone = 0,     ///< FrameDecoder::feed: no complete frame yet (also for an empty frame between two 0x00)
  kMessage,      ///< out holds a valid message
  kTruncated,    ///< ended inside a COBS block, or shorter than header + CRC
  kCrcError,     ///< CRC mismatch
  kOversized,    ///< longer than the decoder's buffer
  kUnknownType,  ///< good CRC, undefined type
  kBadVersion,   ///< good CRC, version ≠ kProtocolVersion
  kBadLength,    ///< good CRC, body length wrong for the type
};

/// Checks and decodes one complete payload ‖ CRC (already COBS-decoded, no delimiter) of n bytes into out,
/// in the order: length ≥ 5, CRC, version, type, body length. out is written only on kMessage. Used by
/// FrameDecoder; exposed for tests and tools. frame may be null only when n == 0.
DecodeStatus decode_payload(const uint8_t* frame, size_t n, Message& out);

/// Streaming frame decoder over a caller-provided buffer; use FrameDecoder<N> below, which owns its buffer.
/// Not copyable (it points into its own storage).
class FrameDecoderBase {
 public:
  FrameDecoderBase(const FrameDecoderBase&) = delete;
  FrameDecoderBase& operator=(const FrameDecoderBase&) = delete;

  /// Feeds one received byte. Returns kMessage (and fills out) when this byte (0x00) ended a valid frame;
  /// an error status when it ended or overflowed a bad frame (that frame is dropped and counted; after
  /// kOversized the rest up to the next 0x00 is skipped silently); kNone otherwise. out is untouched unless
  /// kMessage is returned. Never reads or writes outside its buffer, whatever the input.
  DecodeStatus feed(uint8_t byte, Message& out);

  /// Forgets a partial frame (the next bytes start a new frame); counters are kept.
  void reset_frame();
  /// Counters since construction (wrapping).
  const DecoderCounters& counters() const { return counters_; }
  /// Payload ‖ CRC of the last good frame (valid right after feed() returned kMessage, until the next feed).
  const uint8_t* last_frame() const { return buf_; }
  /// Its length (bytes).
  uint8_t last_frame_length() const { return last_len_; }
  /// Buffer capacity (largest accepted payload + CRC).
  uint8_t capacity() const { return cap_; }

 protected:
  FrameDecoderBase(uint8_t* buf, uint8_t cap);

 private:
  DecodeStatus finish_frame(Message& out);
  bool push(uint8_t b);

  uint8_t* buf_;
  uint8_t cap_;
  uint8_t len_ = 0;         // decoded bytes of the current frame
  uint8_t last_len_ = 0;
  uint8_t remaining_ = 0;   // data bytes left in the current COBS block; 0 = next byte is a code byte
  bool zero_pending_ = false;  // the previous block ended with an implied zero (emitted if another block follows)
  bool skipping_ = false;      // oversized: drop bytes until the next 0x00
  bool started_ = false;       // at least one byte of the current frame seen
  bool have_seq_ = false;
  uint8_t last_seq_ = 0;
  DecoderCounters counters_ = DecoderCounters{0, 0, 0, 0, 0, 0, 0, 0};
};

/// A FrameDecoder holding payload ‖ CRC frames of up to Capacity bytes; longer frames count as oversized.
/// The robot uses kMaxCommandFrameBytes (it only accepts commands), hosts use kMaxFrameBytes.
template <uint8_t Capacity>
class FrameDecoder : public FrameDecoderBase {
  static_assert(Capacity >= kHeaderBytes + kCrcBytes, "a decoder must hold at least a header and a CRC");

 public:
  FrameDecoder() : FrameDecoderBase(storage_, Capacity) {}

 private:
  uint8_t storage_[Capacity];
};

/// Decoder for everything (host side).
using HostDecoder = FrameDecoder<kMaxFrameBytes>;
/// Decoder sized for commands only (robot side).
using CommandDecoder = FrameDecoder<kMaxCommandFrameBytes>;

/// x·scale rounded to nearest (halves away from zero) and saturated to ±32767; a non-finite product gives
/// kNotAvailableI16. One float multiplication; the rest is integer work on the bits.
int16_t to_fixed_i16(real x, real scale);

}  // namespace proto
}  // namespace core
