#include "firmware/adc_scan.h"

#include <Arduino.h>
#include <avr/io.h>

namespace fw {
namespace {

static_assert(kPinThrottle == 14 && kPinSteer == 15 && kPinGasMethane == 16 && kPinGasCo == 17,
              "values[] is indexed by ADC channel: A0 throttle, A1 steer, A2 methane, A3 CO");

uint8_t g_channel;

void start(uint8_t channel) {
  g_channel = channel;
  ADMUX = static_cast<uint8_t>((1 << REFS0) | channel);  // AVcc reference, as analogRead's DEFAULT
  ADCSRA |= 1 << ADSC;
}

}  // namespace

void adc_begin(uint16_t values[kAdcChannelCount]) {
  for (uint8_t ch = 0; ch < kAdcChannelCount; ++ch) values[ch] = static_cast<uint16_t>(analogRead(kPinThrottle + ch));
  start(0);
}

void adc_poll(uint16_t values[kAdcChannelCount]) {
  if (ADCSRA & (1 << ADSC)) return;  // still converting
  values[g_channel] = ADC;           // ADCL then ADCH
  start(static_cast<uint8_t>(g_channel + 1 < kAdcChannelCount ? g_channel + 1 : 0));
}

}  // namespace fw
