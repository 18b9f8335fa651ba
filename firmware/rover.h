#pragma once
/// \file rover.h
/// The board layer around core::Controller: the Arduino sketch's setup() and loop() bodies.
///
/// rover_loop() is a fixed-rate loop (config.h kLoopPeriodUs, 400 Hz), one core::Controller::step per
/// period:
///   1. wait for the period's start; in.now_us = the scheduled start time (jitter-free, so the 5 ms control
///      tick falls on every second loop); more than one period late → the schedule restarts from now;
///   2. inputs: encoder counts (atomic copy), Geiger pulses and index flag (PCINT0), the ADC channel that
///      finished converting (round-robin A0..A3), I2C: the IMU in loops where the controller will run its
///      5 ms control tick, the LM75 every 250 ms in the others, and every loop one status poll of a
///      VL53L0X measurement in flight (range_new when done);
///   3. received bytes → Controller::feed_byte (and the text-command matcher);
///   4. Controller::step;
///   5. the four bridge duties → analogWrite (only when changed); on step_pulse: DIR, a STEP pulse, and a
///      VL53L0X measurement is started for the new angle;
///   6. in loops without a control tick: Controller::take_tx, at most 32 B and never more than the free
///      UART buffer → Serial.write (never blocks);
///   7. wdt_reset() only if out.loop_ok; loop_exec_us = micros() at the end − at the start (reported in
///      the next step's inputs).
namespace fw {

/// Brings the board up: bridge pins LOW first (they are already LOW since .init3, see reset_cause.h), then
/// stepper pins, UART, encoders, pin-change inputs, ADC, I2C sensors; in console mode prints a "# ..."
/// banner with the reset cause; arms the 250 ms watchdog last.
void rover_setup();

/// One fixed-rate loop iteration (waits for its slot first).
void rover_loop();

}  // namespace fw
