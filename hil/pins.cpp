#include "hil/pins.h"

#include <vector>

#include "firmware/board_pins.h"
#include "hil/avr.h"
#include "sim/run/runner.h"

namespace hil {

namespace {

// The bridge pins on the registers assumed below (firmware/board_pins.h is the source of the map).
static_assert(fw::uno_port(fw::kPinLeftIn1) == 'B' && fw::uno_bit(fw::kPinLeftIn1) == 1, "left IN1 = D9 = PB1 = OC1A");
static_assert(fw::uno_port(fw::kPinLeftIn2) == 'B' && fw::uno_bit(fw::kPinLeftIn2) == 2, "left IN2 = D10 = PB2 = OC1B");
static_assert(fw::uno_port(fw::kPinRightIn1) == 'D' && fw::uno_bit(fw::kPinRightIn1) == 5, "right IN1 = D5 = PD5 = OC0B");
static_assert(fw::uno_port(fw::kPinRightIn2) == 'D' && fw::uno_bit(fw::kPinRightIn2) == 6, "right IN2 = D6 = PD6 = OC0A");

bool bit(uint8_t v, int b) { return (v >> b) & 1u; }

}  // namespace

BridgeRegisters read_bridge_registers(const Avr& avr) {
  BridgeRegisters r;
  r.tccr0a = avr.data(reg::kTccr0A);
  r.tccr1a = avr.data(reg::kTccr1A);
  r.ocr0a = avr.data(reg::kOcr0A);
  r.ocr0b = avr.data(reg::kOcr0B);
  r.ocr1a = avr.data(reg::kOcr1AL);
  r.ocr1b = avr.data(reg::kOcr1BL);
  r.portb = avr.data(reg::kPortB);
  r.portd = avr.data(reg::kPortD);
  r.ddrb = avr.data(reg::kDdrB);
  r.ddrd = avr.data(reg::kDdrD);
  return r;
}

uint8_t pin_duty(uint8_t com, uint8_t ocr, bool is_output, bool port_high) {
  if (is_output && (com & 3u) == 2u) return ocr;
  if (is_output && (com & 3u) == 3u) return static_cast<uint8_t>(255u - ocr);
  return is_output && port_high ? 255 : 0;
}

std::array<uint8_t, 4> bridge_pin_duties(const BridgeRegisters& r) {
  // COM1A = TCCR1A[7:6], COM1B = [5:4]; COM0A = TCCR0A[7:6], COM0B = [5:4].
  return {pin_duty(static_cast<uint8_t>(r.tccr1a >> 6), r.ocr1a, bit(r.ddrb, 1), bit(r.portb, 1)),
          pin_duty(static_cast<uint8_t>(r.tccr1a >> 4), r.ocr1b, bit(r.ddrb, 2), bit(r.portb, 2)),
          pin_duty(static_cast<uint8_t>(r.tccr0a >> 4), r.ocr0b, bit(r.ddrd, 5), bit(r.portd, 5)),
          pin_duty(static_cast<uint8_t>(r.tccr0a >> 6), r.ocr0a, bit(r.ddrd, 6), bit(r.portd, 6))};
}

std::array<core::BridgeOutput, 2> decode_bridges(const BridgeRegisters& r) {
  const std::array<uint8_t, 4> d = bridge_pin_duties(r);
  return {core::decode_pins(d[0], d[1]), core::decode_pins(d[2], d[3])};
}

void encoder_edges(int64_t from, int64_t to, double t0_s, double dt_s, std::vector<EncoderEdge>& out) {
  const int64_t n = to > from ? to - from : from - to;
  const int64_t dir = to > from ? 1 : -1;
  sim::QuadratureLevels prev = sim::quadrature_levels(from);
  for (int64_t k = 1; k <= n; ++k) {
    const sim::QuadratureLevels next = sim::quadrature_levels(from + dir * k);
    const double t = sim::board::edge_time(t0_s, dt_s, n, k);
    if (next.a != prev.a) out.push_back({t, false, next.a});
    if (next.b != prev.b) out.push_back({t, true, next.b});
    prev = next;
  }
}

}  // namespace hil
