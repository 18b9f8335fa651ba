#include "firmware/rover.h"

#include <Arduino.h>
#include <avr/pgmspace.h>
#include <avr/wdt.h>
#include <string.h>

#include "core/controller.h"
#include "core/loop_plan.h"
#include "firmware/adc_scan.h"
#include "firmware/board_pins.h"
#include "firmware/config.h"
#include "firmware/console_command.h"
#include "firmware/encoders.h"
#include "firmware/i2c_bus.h"
#include "firmware/idle_wait.h"
#include "firmware/lm75.h"
#include "firmware/mpu6050.h"
#include "firmware/pin_events.h"
#include "firmware/reset_cause.h"
#include "firmware/vl53l0x.h"

namespace fw {
namespace {

// The controller's parameters (the defaults), a constant in flash. Built as an ordinary local, the
// ~110-byte ControllerParams initialiser becomes a hidden constant image in .data, i.e. RAM on the AVR;
// from PROGMEM it costs no RAM beyond a stack temporary while g_ctrl is constructed. constexpr makes
// the compiler prove it is a compile-time constant (a run-time initialiser cannot write to flash).
// Console mode at power-up (config.h) is switched on in rover_setup(), like the typed command.
constexpr core::ControllerParams kParams PROGMEM = core::ControllerParams();
static_assert(kParams.control_period_us % kLoopPeriodUs == 0,
              "the loop period must divide the controller's control period");
static_assert(kParams.control_period_us >= 2 * kLoopPeriodUs,
              "take_tx runs only in loops without a control tick (core/loop_plan.h): at least two loops per tick are needed");

// A stack copy of kParams: the union keeps the member from being default-initialised (which would bring
// the RAM image back); ControllerParams is plain data, so a byte copy makes a valid object.
struct ParamsFromFlash {
  ParamsFromFlash() { memcpy_P(&p, &kParams, sizeof p); }
  union {
    core::ControllerParams p;
  };
};

#if __cplusplus >= 201402L
// Checked here, so the run-time validation is not linked.
static_assert(core::validate_constexpr(kParams) == core::ControllerParamError::kOk,
              "the flashed ControllerParams must be valid");
core::Controller g_ctrl(ParamsFromFlash().p, core::CompileTimeValidated{});
#else
core::Controller g_ctrl(ParamsFromFlash().p);  // gnu++11 (the Arduino IDE's default): validated at start-up
#endif
core::ControllerInputs g_in;
Vl53l0x g_ranger;
Mpu6050 g_imu;
TextCommandMatcher g_text;
uint16_t g_adc[kAdcChannelCount];
uint32_t g_next_us;        // scheduled start of the next loop (micros)
uint8_t g_duty[4];         // duties last written to IN1/IN2 left, IN1/IN2 right
bool g_dir_cw;             // level last written to DIR
bool g_console;
core::LoopPlanState g_plan;  // which sensor reads, range steps and transmits each loop runs: core/loop_plan.h

const uint8_t kBridgePins[4] = {kPinLeftIn1, kPinLeftIn2, kPinRightIn1, kPinRightIn2};

void print_banner() {
  Serial.print(F("# georover console mode, reset: "));
  Serial.print(reinterpret_cast<const __FlashStringHelper*>(reset_cause_name_P(reset_cause_of(reset_flags()))));
  Serial.print(F("\r\n"));
}

// Console mode from a typed command (or kConsoleAtPowerUp): the controller switches to text output, starts
// the scan and forgets the typed text in its frame decoder.
void enter_console() {
  if (g_console) return;
  g_console = true;
  g_ctrl.set_console(true);
  print_banner();
}

void receive() {
  int c;
  while ((c = Serial.read()) >= 0) {
    const uint8_t b = static_cast<uint8_t>(c);
    g_ctrl.feed_byte(b);
    const TextCommand t = g_text.feed(b);
    if (t == TextCommand::kConsole) {
      enter_console();
    } else if (t == TextCommand::kBinary && g_console) {
      g_console = false;
      g_ctrl.set_console(false);
    }
  }
}

void read_imu(uint16_t now_ms) {
  ImuSample s;
  g_in.imu_valid = g_imu.read(now_ms, &s);
  if (g_in.imu_valid) {
    memcpy(g_in.accel_mps2, s.accel_mps2, sizeof g_in.accel_mps2);
    g_in.gyro_z_radps = s.gyro_radps[2];
  }
}

void read_sensors(uint16_t now_ms, const core::LoopPlan& plan) {
  core::ControllerInputs& in = g_in;
  encoders_read(in.encoder_counts);
  pin_events_take(&in.geiger_pulses, &in.index_pulse);
  if (plan.adc()) {
    adc_poll(g_adc);
    in.throttle_adc = g_adc[0];
    in.steer_adc = g_adc[1];
    in.gas_adc[0] = g_adc[2];
    in.gas_adc[1] = g_adc[3];
  }
  if (plan.imu_read()) read_imu(now_ms);
  if (plan.temperature_read()) in.temperature_valid = lm75_read(&in.temperature_c);
  in.range_new = false;
  if (plan.range_read()) {
    const Vl53l0x::Poll r = g_ranger.poll(now_ms);
    if (r != Vl53l0x::Poll::kBusy) g_plan.range_in_flight = false;
    if (r == Vl53l0x::Poll::kDone) {
      in.range_new = true;
      in.range_mm = g_ranger.range_mm();
      in.range_status = g_ranger.range_status();
    }
  }
}

void apply(const core::ControllerOutputs& out, core::LoopPlan plan) {
  const uint8_t duty[4] = {out.left.in1_duty, out.left.in2_duty, out.right.in1_duty, out.right.in2_duty};
  for (uint8_t i = 0; i < 4; ++i) {
    if (duty[i] != g_duty[i]) {
      g_duty[i] = duty[i];
      analogWrite(kBridgePins[i], duty[i]);  // 0 and 255 become digitalWrite LOW / HIGH in the core
    }
  }
  if (out.step_pulse) {
    if (out.step_dir_cw != g_dir_cw) {
      g_dir_cw = out.step_dir_cw;
      digitalWrite(kPinStepperDir, g_dir_cw ? HIGH : LOW);
    }
    digitalWrite(kPinStepperStep, HIGH);
    delayMicroseconds(2);  // plus ~4 µs for digitalWrite itself; A4988/DRV8825 need ≥ 1-2 µs
    digitalWrite(kPinStepperStep, LOW);
    // The measurement for the new angle: part 1 of its start now or in a later loop (core/loop_plan.h).
    if (core::loop_plan_step_made(g_plan, plan) != 0 && !g_ranger.start(static_cast<uint16_t>(millis()), 1))
      g_plan.range_in_flight = false;
  }
}

// At most core::kLoopTransmitMaxBytes per call; a byte costs ~7.5 µs through HardwareSerial::write.
constexpr size_t kTxChunk = core::kLoopTransmitMaxBytes;

void transmit() {
  uint8_t buf[kTxChunk];
  const int room = Serial.availableForWrite();
  if (room <= 0) return;
  const size_t n = g_ctrl.take_tx(buf, static_cast<size_t>(room) < kTxChunk ? static_cast<size_t>(room) : kTxChunk);
  if (n > 0) Serial.write(buf, n);
}

}  // namespace

void rover_setup() {
  for (uint8_t i = 0; i < 4; ++i) analogWrite(kBridgePins[i], 0);  // motors off before anything else
  pinMode(kPinStepperStep, OUTPUT);
  digitalWrite(kPinStepperStep, LOW);
  g_dir_cw = g_ctrl.outputs().step_dir_cw;
  pinMode(kPinStepperDir, OUTPUT);
  digitalWrite(kPinStepperDir, g_dir_cw ? HIGH : LOW);
  Serial.begin(kSerialBaud);
  encoders_begin();
  pin_events_begin();
  adc_begin(g_adc);
  i2c::begin();
  const uint16_t now_ms = static_cast<uint16_t>(millis());
  g_imu.init();
  read_imu(now_ms);  // the first steps are not tick loops: start with a valid sample
  g_ranger.init();
  g_plan.temperature_read_ms = now_ms;
  g_in.temperature_valid = lm75_read(&g_in.temperature_c);
  g_ctrl.set_reset_flags(reset_flags());  // MCUSR from .init3: reported in every Telemetry
  if (kConsoleAtPowerUp) enter_console();
  idle_wait_begin();
  wdt_enable(WDTO_250MS);
  g_next_us = micros();
}

void rover_loop() {
  constexpr uint32_t kPeriod = kLoopPeriodUs;
  idle_wait_until(g_next_us);  // asleep until just before the slot (firmware/idle_wait.h)
  uint32_t start = micros();
  if (start - g_next_us >= kPeriod) g_next_us = start;  // far behind: restart the schedule, do not burst
  // The scheduled start, not micros(): with the loop at exactly half the control period, ticks fall due on
  // loop starts, and micros() jitter of a few µs would move single ticks to the neighbouring loop (2.5 and
  // 7.5 ms tick intervals, twice the speed quantisation). The controller's rate is right either way.
  g_in.now_us = g_next_us;
  g_next_us += kPeriod;
  const uint16_t now_ms = static_cast<uint16_t>(millis());

  const core::LoopPlan plan = core::plan_loop(g_plan, g_ctrl.control_tick_due(g_in.now_us), now_ms);

  read_sensors(now_ms, plan);
  receive();
  const core::ControllerOutputs& out = g_ctrl.step(g_in);
  apply(out, plan);
  if (plan.range_start_part() != 0 && !g_ranger.start(now_ms, plan.range_start_part())) g_plan.range_in_flight = false;
  if (plan.transmit()) transmit();
  if (out.loop_ok) wdt_reset();
  const uint32_t exec = micros() - start;
  g_in.loop_exec_us = static_cast<uint16_t>(exec > 0xFFFFu ? 0xFFFFu : exec);
}

}  // namespace fw
