#pragma once
/// \file controller.h
/// core::Controller — the robot's low-level brain: everything the Arduino Uno firmware decides, as a pure
/// step function with no hardware access, so that the same code runs on the Uno, inside simavr, and
/// in-process in the host simulator (and every host test of it tests what is flashed).
///
/// One loop of the firmware (or of the simulator, at the same rate); which of the sensor reads, range
/// starts and take_tx a given loop runs is core::plan_loop's plan (core/loop_plan.h):
///
///     static ControllerInputs in;  // static: on the AVR it is then its own initial image, no copy in RAM
///     in.now_us = micros(); encoder counts (copied with interrupts off), IMU, ADCs, flags; range_new and
///     index_pulse set when the range reading / magnet edge arrived since the previous loop
///     while (Serial.available()) ctrl.feed_byte(Serial.read());
///     const ControllerOutputs& out = ctrl.step(in);
///     analogWrite(L_IN1, out.left.in1_duty) ... (four pins); if out.step_pulse: one step pulse, then
///     start one range measurement (its result is the reading of that step)
///     n = ctrl.take_tx(buf, Serial.availableForWrite()); Serial.write(buf, n);
///     in.loop_exec_us = micros() - start_of_loop;
///     if (out.loop_ok) wdt_reset();
///
/// The host simulator runs the same object in process at the same loop rate: it fills ControllerInputs from
/// its sensor models (time from the simulation clock), passes the companion's encoded commands to
/// feed_byte(), hands take_tx() bytes to the companion (companion::RobotLink decodes them), and turns the
/// pin duties into motor voltages with core::bridge_voltage_v / bridge_is_open_circuit. Under simavr the same logic runs as
/// the flashed firmware. docs/protocol.md describes the serial side and the behaviour the companion sees.
///
/// Modes (proto::Mode): BOOT (after reset: motors coast, waits for SetMode), MANUAL (the paper's joystick,
/// open-loop duty by default, see ControllerParams::manual_closed_loop; armed only once the stick has been
/// seen centred), AUTO (wheel-speed or (v, ω) setpoints over serial, closed-loop PID per side; slowing down
/// when the link falls silent, HOLD after command_timeout_ms), HOLD (entered from any mode: a still-turning
/// side is first braked against its motion — at the back-EMF of its ground speed less hold_brake_current_a's
/// I·R/n, or hold_reverse_duty without the IMU — then each side holds its encoder position against a slope:
/// core/hold_policy.h).
///
/// Closed loop: per side, speed from encoder count differences over the control period, low-pass filtered,
/// core::Pid in volts at control_period_us (≥ 200 Hz by default), volts → duty (·255/supply), slew limit,
/// deadband compensation and the TA6586 pin encoding (core::bridge_encode). A zero setpoint is a stop: a
/// command against the wheels' motion is cut to 0 at once (a driving one slews to 0) and the bridge brakes;
/// the PID is reset. The parts: core/speed_loop.h (speed estimate, stall, link slowdown),
/// core/hold_policy.h (HOLD), core/sensor_checks.h (sensor failsafes), core/telemetry_fields.h.
///
/// Memory: all storage inside the object (no heap); sizeof is reported by scripts/controller-avr-size.
#include "core/controller_io.h"
#include "core/controller_params.h"
#include "core/hbridge.h"
#include "core/hold_policy.h"
#include "core/joystick.h"
#include "core/kinematics.h"
#include "core/mode_policy.h"
#include "core/pid.h"
#include "core/pose.h"
#include "core/protocol.h"
#include "core/scan.h"
#include "core/sensor_checks.h"
#include "core/speed_loop.h"
#include "core/telemetry_fields.h"

namespace core {



/// The controller. Not thread-safe: call feed_byte, step and take_tx from the main loop (an ISR may only
/// queue bytes). Not copyable.
class Controller {
 public:
  /// Invalid params (validate() ≠ kOk) leave the controller inert: it stays in BOOT with the motors off,
  /// kFaultConfig active, and refuses MANUAL/AUTO.
  explicit Controller(const ControllerParams& params = ControllerParams{});
  /// For parameters with static_assert(validate_constexpr(params) == ControllerParamError::kOk): no
  /// run-time validation (the firmware's flashed parameters).
  Controller(const ControllerParams& params, CompileTimeValidated);
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Feeds one received serial byte; complete commands are applied at once (at the time of the last step).
  void feed_byte(uint8_t byte);

  /// One loop: reads the inputs, runs the failsafes, the control law at its fixed rate and the scan, and
  /// returns the outputs (valid until the next step). The first call only initialises (motors coast).
  /// Control ticks keep the rate 1/control_period_us over the long run whatever the step timing: each tick
  /// is due when the time since the first step passes the next multiple of the period, and measures its own
  /// interval (speed, PID and slew use the real time since the previous tick). After a stall longer than a
  /// period, one tick runs at once and at most one catch-up tick at the next step; the rest is dropped.
  const ControllerOutputs& step(const ControllerInputs& in);

  /// True when step() with in.now_us = now_us would run a control tick (the firmware uses it to keep the
  /// IMU read and the tick in the same loop, and Telemetry building out of it). False before the first
  /// step and while the parameters are invalid. Changes nothing.
  bool control_tick_due(uint32_t now_us) const;

  /// Copies up to n bytes of pending output (frames, or console text) into buf and returns the count.
  /// Frames are produced on demand in the order: FaultEvent, Ack, ScanBatch, Telemetry; when the link is
  /// slower than the data, Telemetry is sent late with fresh values and excess scan points are dropped
  /// (counted in tx_dropped). buf may be null only when n == 0.
  size_t take_tx(uint8_t* buf, size_t n);

  /// Switches console (text) output on or off at run time. On: from the next take_tx only "angle,range,"
  /// lines are sent (pending frames and acks are dropped), and the scan starts if it is not running (as at
  /// power-up with console_mode; not with invalid parameters). Off: a 0x00 goes out first, then frames;
  /// the scan keeps running (ScanControl stops it). Either way the command decoder forgets a partial frame,
  /// so typed text before the switch is not counted as a malformed frame.
  void set_console(bool on);

  /// Records why the MCU started: MCUSR as captured at reset (proto::ResetFlag bits: PORF 0, EXTRF 1,
  /// BORF 2, WDRF 3; other bits are ignored). Sent in every Telemetry (reset_flags). 0 until called
  /// (unknown). Call once, before the first step.
  void set_reset_flags(uint8_t mcusr_bits) {
    s_.reset_flags = static_cast<uint8_t>(mcusr_bits & proto::kResetFlagsMask);
  }

  // --- introspection (host simulator, tests, firmware diagnostics)
  proto::Mode mode() const { return s_.mode; }
  uint16_t faults_active() const { return s_.faults_active; }
  uint16_t faults_latched() const { return s_.faults_latched; }
  bool manual_armed() const { return s_.manual_armed; }
  bool scanning() const { return s_.scanning; }
  /// True while console (text) output is on (console_mode at power-up, or set_console).
  bool console() const { return s_.console; }
  /// The reset flags given to set_reset_flags (proto::ResetFlag bits), 0 if never set.
  uint8_t reset_flags() const { return s_.reset_flags; }
  /// Filtered measured wheel speed of side 0 (left) or 1 (right) (rad/s).
  real wheel_speed_radps(uint8_t side) const { return s_.speed_radps[side & 1u]; }
  /// Wheel-speed setpoint of a side as commanded (rad/s); 0 outside closed-loop driving.
  real setpoint_radps(uint8_t side) const { return s_.setpoint_radps[side & 1u]; }
  /// Factor the link slowdown applies to the setpoints (1 = none, 0 = stopped).
  real link_scale() const { return s_.link_scale; }
  /// Applied signed command of a side (−255..255).
  int16_t command(uint8_t side) const { return s_.cmd[side & 1u]; }
  /// True while side 0 (left) or 1 (right) holds its position in HOLD (hill hold).
  bool holding_position(uint8_t side) const { return (s_.hold.hold_position >> (side & 1u)) & 1u; }
  /// The active braking's body forward speed estimate (m/s): from the wheels at HOLD, then the IMU's
  /// forward specific force integrated; meaningful while active_braking().
  real brake_speed_estimate_mps() const { return s_.hold.brake_v_mps; }
  /// The ground-speed observer's slow part of the forward specific force (m/s²): g·sin θ on a slope.
  real accel_bias_estimate_mps2() const { return s_.hold.accel_bias_mps2; }
  /// True while side 0 (left) or 1 (right) is braked against its motion after entering HOLD.
  bool active_braking(uint8_t side) const {
    return s_.hold.active_brake == kHoldBrakeStarting || ((s_.hold.active_brake >> (side & 1u)) & 1u);
  }
  const proto::DecoderCounters& rx_counters() const { return decoder_.counters(); }
  const ControllerOutputs& outputs() const { return out_; }
  ControllerParamError param_error() const { return param_error_; }
  const ControllerParams& params() const { return p_; }
  uint32_t time_ms() const { return s_.time_ms; }
  uint16_t tx_dropped() const { return s_.tx_dropped; }
  /// Odometry since the last Telemetry, in the body frame at that Telemetry: the encoder increments of both
  /// sides (up to the last step) as one constant-twist arc (diff-drive kinematics; exact for constant
  /// wheel speeds, like integrate_exact).
  Pose2 odometry_increment() const;

 private:
  Controller(const ControllerParams& params, ControllerParamError error);
  void enter_mode(proto::Mode m);
  void remember_inputs(const ControllerInputs& in);
  void handle_command(const proto::Message& m);
  void push_ack(const proto::Message& m, proto::AckResult r);
  void set_wheel_setpoints(real left_radps, real right_radps);
  void raise_event(uint16_t bits);
  void set_condition(uint16_t bit, bool present);
  bool imu_usable() const;
  void check_sensors(const ControllerInputs& in);
  /// The low 16 bits of time_ms: timers below are 16-bit (intervals up to 65 s; half the AVR code of 32-bit).
  uint16_t ms16() const { return static_cast<uint16_t>(s_.time_ms); }
  uint16_t since_ms(uint16_t t0) const { return static_cast<uint16_t>(ms16() - t0); }
  void control_tick(const ControllerInputs& in, uint32_t dt_us);
  void start_scan();
  void scan_step(const ControllerInputs& in);
  void add_scan_point(uint16_t range_mm, uint8_t status);
  bool joystick_centred(const ControllerInputs& in) const;
  bool closed_loop() const;
  bool batch_ready() const;
  bool build_next_frame();
  void build_telemetry(proto::Message& m);
  uint8_t status_bits() const;

  // The inputs Telemetry reports, kept from the last step.
  struct Sensed {
    int32_t encoder_counts[2];
    real gyro_z_radps;
    real accel_mps2[3];
    real temperature_c;
    int16_t current_ma[2];
    uint16_t gas_adc[2];
    bool imu_valid;
    bool temperature_valid;
  };

  static constexpr uint8_t kAckQueue = 4;

  // Every mutable scalar, in one plain struct that the constructor zeroes in one go (per-field
  // initialisers cost about 4 bytes of AVR flash per byte of state).
  struct State {
    // Derived constants (no divisions in the loop where avoidable).
    WheelSpeedConstants wheel;  // counts → rad, the speed filter, the encoder-glitch limit (core/speed_loop.h)
    HoldConstants k;         // duty per volt, back-EMF and current-limit margin in duty units
    real yaw_per_wheel_rad;  // R / C
    TiltThresholds tilt;     // cos² of the tilt limits (core/sensor_checks.h)
    // Time.
    uint32_t last_us;
    uint32_t time_ms;
    uint32_t ms_rem_us;
    uint32_t last_tick_us;      // now_us of the last control tick (or of the first step)
    uint16_t ctrl_accum_us;     // time past the last tick's due time (µs), < control_period_us
    uint32_t telem_accum_us;
    uint32_t telem_period_us;
    uint32_t loop_period_max_us;
    uint16_t loop_exec_max_us;
    bool started;
    // Mode and setpoints.
    proto::Mode mode;
    bool manual_armed;
    uint16_t last_cmd_ms;
    real setpoint_radps[2];
    real link_scale;          // factor on the setpoints: 1, falling to 0 while the link is silent (AUTO)
    int16_t cmd[2];
    HoldState hold;           // HOLD's braking and hill hold, the ground-speed observer (core/hold_policy.h)
    // Wheels.
    int32_t last_counts[2];
    real speed_radps[2];
    int32_t odom_counts[2];  // encoder counts at the last Telemetry
    real gyro_sum_radps;     // Σ of the ticks' yaw-rate samples since the last Telemetry
    uint16_t gyro_ticks;     // how many (the longest telemetry period, 65.5 s, has 13,107 ticks)
    StallWatch stall[2];
    Sensed sensed;
    // Faults.
    uint16_t faults_active;
    uint16_t faults_latched;
    uint16_t faults_unsent;
    SensorCheckState checks;  // the sensor failsafes' memory (core/sensor_checks.h)
    uint32_t geiger_total;
    // Scan.
    bool scanning;
    bool awaiting_range;
    uint16_t step_period_ms;
    uint16_t last_step_ms;
    uint8_t batch_count;
    uint16_t batch_first_ms;
    proto::ScanPointWire batch[proto::kMaxScanBatchPoints];
    // Transmit.
    bool console;
    uint8_t reset_flags;
    bool telemetry_due;
    uint8_t tx_seq;
    uint8_t frame_len;
    uint8_t frame_pos;
    uint8_t ack_count;
    uint16_t tx_dropped;
    proto::Ack acks[kAckQueue];
    uint8_t frame[proto::kMaxWireBytes];
  };

  // s_ first: on the AVR, members within 63 bytes of `this` are reached with one displacement load.
  State s_;
  ControllerParams p_;
  ControllerParamError param_error_;
  Pid pid_[2];
  proto::CommandDecoder decoder_;
  ScanAssembler<1> scan_;  // bookkeeping of the angle and the index; the points are streamed, not stored
  ControllerOutputs out_;
};

}  // namespace core
