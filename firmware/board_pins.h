#pragma once
/// \file board_pins.h
/// The rover's Arduino Uno pin map and I2C addresses — the one place both the firmware and the simavr
/// bridge (hil/) take them from. Host-safe: only <stdint.h>, no Arduino or AVR headers, so hil/ and tests
/// may include it too. Pin numbers are Arduino digital pin numbers (A0..A5 = 14..19 on the Uno's
/// "standard" variant); uno_port() / uno_bit() give the ATmega328P port and bit of a pin.
///
/// | pin | AVR | use |
/// |---|---|---|
/// | D0/D1 | PD0/PD1 | UART to the companion, 115200 baud 8N1 |
/// | D2 | PD2 INT0 | left encoder A  (D4 = PD4: left encoder B) |
/// | D3 | PD3 INT1 | right encoder A (D7 = PD7: right encoder B) |
/// | D9, D10 | PB1 OC1A, PB2 OC1B | left TA6586 IN1, IN2 (analogWrite, Timer1 8-bit phase-correct, ~490 Hz) |
/// | D5, D6 | PD5 OC0B, PD6 OC0A | right TA6586 IN1, IN2 (analogWrite, Timer0 fast PWM, ~977 Hz) |
/// | D8 | PB0 PCINT0 | scanner index magnet, INPUT_PULLUP, active low (falling edge = index) |
/// | D11, D12 | PB3, PB4 | stepper STEP, DIR (HIGH = clockwise) |
/// | D13 | PB5 PCINT5 | Geiger counter pulses, INPUT_PULLUP, falling edges counted |
/// | A0, A1 | PC0, PC1 | joystick throttle VRy, steer VRx |
/// | A2, A3 | PC2, PC3 | MQ-4 methane, MQ-7 CO analog outputs |
/// | A4, A5 | PC4 SDA, PC5 SCL | I2C 400 kHz: VL53L0X 0x29, MPU-6050 0x68, LM75 0x48 |
#include <stdint.h>

namespace fw {

// --- UART (D0 RX, D1 TX)
constexpr uint32_t kSerialBaud = 115200;  ///< companion link (the paper's sketch used 9600)

// --- Wheel encoders: A on an external interrupt (both edges), B read in the ISR (x2 decoding)
constexpr uint8_t kPinLeftEncoderA = 2;   ///< PD2, INT0
constexpr uint8_t kPinLeftEncoderB = 4;   ///< PD4
constexpr uint8_t kPinRightEncoderA = 3;  ///< PD3, INT1
constexpr uint8_t kPinRightEncoderB = 7;  ///< PD7

// --- TA6586 H-bridges (IN1 PWM = forward, IN2 PWM = reverse, both LOW = coast, both HIGH = brake)
constexpr uint8_t kPinLeftIn1 = 9;    ///< PB1, OC1A (the paper's MOTOR_IN1)
constexpr uint8_t kPinLeftIn2 = 10;   ///< PB2, OC1B (the paper's MOTOR_IN2)
constexpr uint8_t kPinRightIn1 = 5;   ///< PD5, OC0B
constexpr uint8_t kPinRightIn2 = 6;   ///< PD6, OC0A

// --- Range scanner
constexpr uint8_t kPinScanIndex = 8;    ///< PB0, PCINT0: index magnet (Hall switch to GND), active low
constexpr uint8_t kPinStepperStep = 11; ///< PB3: one step per HIGH pulse (≥ 2 µs)
constexpr uint8_t kPinStepperDir = 12;  ///< PB4: HIGH = clockwise (the sketch's dirPin)

// --- Geiger counter
constexpr uint8_t kPinGeiger = 13;  ///< PB5, PCINT5: one falling edge per particle (shares the PCINT0 vector)

// --- Analog inputs (ADC channel = pin − 14)
constexpr uint8_t kPinThrottle = 14;  ///< A0, ADC0: joystick VRy, 1023 = forward (the paper's JOY_Y_PIN)
constexpr uint8_t kPinSteer = 15;     ///< A1, ADC1: joystick VRx, 1023 = right
constexpr uint8_t kPinGasMethane = 16;  ///< A2, ADC2: MQ-4 analog out
constexpr uint8_t kPinGasCo = 17;       ///< A3, ADC3: MQ-7 analog out
// H2S (MQ-136) and O2 sensors have no ADC left on the Uno: A4/A5 are the I2C bus (and A6/A7 exist only on
// SMD Nanos). See docs/firmware.md.
constexpr uint8_t kAdcChannelCount = 4;  ///< ADC0..ADC3 are sampled round-robin

// --- I2C (A4 = SDA, A5 = SCL)
constexpr uint32_t kI2cClockHz = 400000;     ///< fast mode
constexpr uint8_t kI2cAddrVl53l0x = 0x29;    ///< time-of-flight ranger on the stepper
constexpr uint8_t kI2cAddrMpu6050 = 0x68;    ///< IMU (AD0 = GND)
constexpr uint8_t kI2cAddrLm75 = 0x48;       ///< LM75-type temperature sensor (A2..A0 = GND)

/// ATmega328P port of an Uno pin: 'D' for 0..7, 'B' for 8..13, 'C' for 14..19 (A0..A5), 0 otherwise.
constexpr char uno_port(uint8_t pin) { return pin < 8 ? 'D' : (pin < 14 ? 'B' : (pin < 20 ? 'C' : 0)); }
/// Bit of that pin in its port (0..7); 0xFF for a pin the Uno does not have.
constexpr uint8_t uno_bit(uint8_t pin) {
  return pin < 8 ? pin : (pin < 14 ? static_cast<uint8_t>(pin - 8) : (pin < 20 ? static_cast<uint8_t>(pin - 14) : 0xFF));
}

}  // namespace fw
