#pragma once
/// \file pins.h
/// The bridge's view of the Uno's pins (map: firmware/board_pins.h) — the H-bridge inputs decoded from the
/// timer and port registers, and the quadrature levels of the encoder inputs.
///
/// simavr 1.6 does not model the 8-bit phase-correct PWM that Arduino's analogWrite uses on Timer1
/// (D9/D10): it never toggles OC1A/OC1B. So the duty of each bridge pin is read from the registers instead:
/// while the timer channel drives the pin (COMnx1:COMnx0 = 10, non-inverting PWM) the duty is its OCR
/// value; after analogWrite(0) or analogWrite(255) the Arduino core disconnects the channel and writes
/// the pin LOW or HIGH, so the duty is 0 or 255 from the PORT bit; a pin that is not an output reads 0
/// (the TA6586 pulls its inputs low). Timer0 (D5/D6, fast PWM) is read the same way for symmetry; its
/// (OCR + 1)/256 high time differs from OCR/255 by less than 0.4 %.
#include <array>
#include <cstdint>
#include <vector>

#include "core/hbridge.h"
#include "sim/sensors/sensor_encoder.h"

namespace hil {

class Avr;

/// The registers the four bridge pins depend on.
struct BridgeRegisters {
  uint8_t tccr0a = 0, tccr1a = 0;  ///< COM bits of Timer0 (OC0A = D6, OC0B = D5) and Timer1 (OC1A = D9, OC1B = D10)
  uint8_t ocr0a = 0, ocr0b = 0, ocr1a = 0, ocr1b = 0;  ///< compare values (OCR1xL: 8-bit PWM)
  uint8_t portb = 0, portd = 0, ddrb = 0, ddrd = 0;
};

/// Reads them from the chip.
BridgeRegisters read_bridge_registers(const Avr& avr);

/// The duty (0..255) one pin shows: com = its two COM bits (COMnx1:COMnx0); 0b10 → ocr, 0b11 (inverting)
/// → 255 − ocr; otherwise (disconnected) 255 if output and PORT high, else 0.
uint8_t pin_duty(uint8_t com, uint8_t ocr, bool is_output, bool port_high);

/// The four pin duties: left IN1 (D9), left IN2 (D10), right IN1 (D5), right IN2 (D6).
std::array<uint8_t, 4> bridge_pin_duties(const BridgeRegisters& r);

/// Left (0) and right (1) bridge outputs: core::decode_pins of each side's (IN1, IN2) duties.
std::array<core::BridgeOutput, 2> decode_bridges(const BridgeRegisters& r);

/// One level change on an encoder input.
struct EncoderEdge {
  double t_s;     ///< when (s)
  bool channel_b; ///< false = A, true = B
  bool level;     ///< new level
};

/// The pin changes that take an encoder from quadrature position `from` to `to` during [t0, t0 + dt):
/// |to − from| steps at sim::board::edge_time(), each step one channel change towards the next position's
/// sim::quadrature_levels (Gray code: A leads B counting up). Appended to `out` in time order.
void encoder_edges(int64_t from, int64_t to, double t0_s, double dt_s, std::vector<EncoderEdge>& out);

}  // namespace hil
