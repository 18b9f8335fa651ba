// Test firmware for the HIL bridge's own tests (tests/hil/): a bare-metal ATmega328P program with the SAME
// pin map and peripheral set-up as the georover firmware (Arduino core conventions), driven by one-letter
// commands over the UART so that the host test decides what happens and when. It is not the robot's
// firmware; it exists so the bridge (UART pacing, TWI device emulation, PWM decoding, quadrature, index,
// Geiger and ADC plumbing) is tested independently of firmware/.
//
// Built by tests/hil/testfw.h with: avr-gcc -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu11 testfw.c
//
// Peripherals, as the Arduino core sets them up:
//  - UART 115200 baud (U2X, UBRR 16), RX interrupt into a 64-byte ring (like HardwareSerial), blocking TX.
//  - Timer0 fast PWM, prescaler 64 (OC0B = D5, OC0A = D6), overflow interrupt = the microsecond clock.
//  - Timer1 8-bit phase-correct PWM, prescaler 64 (OC1A = D9, OC1B = D10): the mode simavr 1.6 does not
//    model, so the bridge must read OCR1A/OCR1B and the COM bits.
//  - analogWrite semantics: 0 → COM off + pin LOW, 255 → COM off + pin HIGH, else COM non-inverting + OCR.
//  - Encoders: INT0/INT1 on any change of A (D2, D3), PCINT2 on B (D4 = PCINT20, D7 = PCINT23); every edge of
//    either channel is decoded with the Gray table (+1 when A leads B).
//  - D8 (PCINT0) index input with pull-up, D13 (PCINT5) Geiger input with pull-up: falling edges counted.
//  - D11 STEP, D12 DIR outputs. ADC on A0..A3 with AVcc reference. TWI master at 400 kHz (interrupt-flagged).
//  - WDR once per main loop (the bridge counts cycles between kicks).
//
// Commands (host → firmware) and replies (firmware → host), binary, little-endian:
//  'G'                     → 'g' loop_count:u32 rx_overflows:u16
//  'X' n:u16               → echoes the next n received bytes unchanged
//  'P' d9 d10 d5 d6        → analogWrite on the four bridge pins; reply 'p'
//  'A'                     → 'a' adc0..adc3:u16
//  'C'                     → 'c' left:i32 right:i32 quad_errors:u16 index_falls:u16 geiger_falls:u16
//  'S' n:u8 dir:u8         → n step pulses on D11 (500 µs high, 500 µs low) with D12 = dir; reply 's'
//  'T' addr reg n          → TWI write reg, repeated start, read n (≤ 16) bytes;  't' status n bytes
//  'U' addr reg value      → TWI write of one register;                            'u' status
//  'N' addr                → TWI address probe (START, SLA+W, STOP);               'n' status
//  'M'                     → 'm' micros:u32
// status: 0 = ACKed throughout, otherwise the TWSR code at the first unexpected state.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <stdint.h>

// ---- time: Timer0 overflow every 1024 µs (prescaler 64 at 16 MHz, 256 counts) ------------------
static volatile uint32_t t0_overflows;
ISR(TIMER0_OVF_vect) { ++t0_overflows; }

static uint32_t micros(void) {
  uint8_t s = SREG;
  cli();
  uint32_t ov = t0_overflows;
  uint8_t t = TCNT0;
  if ((TIFR0 & (1 << TOV0)) && t < 255) ++ov;
  SREG = s;
  return ((ov << 8) + t) * 4u;
}

static void delay_us(uint32_t us) {
  const uint32_t t0 = micros();
  while ((uint32_t)(micros() - t0) < us) {
  }
}

// ---- UART ------------------------------------------------------------------------------------------
static volatile uint8_t rx_buf[64];
static volatile uint8_t rx_head, rx_tail;
static volatile uint16_t rx_overflows;

ISR(USART_RX_vect) {
  const uint8_t c = UDR0;
  const uint8_t next = (uint8_t)((rx_head + 1) & 63);
  if (next != rx_tail) {
    rx_buf[rx_head] = c;
    rx_head = next;
  } else {
    ++rx_overflows;
  }
}

static int rx_get(void) {
  if (rx_head == rx_tail) return -1;
  const uint8_t c = rx_buf[rx_tail];
  rx_tail = (uint8_t)((rx_tail + 1) & 63);
  return c;
}

static uint8_t rx_wait(void) {
  int c;
  while ((c = rx_get()) < 0) {
    __asm__ __volatile__("wdr");
  }
  return (uint8_t)c;
}

static void tx(uint8_t c) {
  while (!(UCSR0A & (1 << UDRE0))) {
  }
  UDR0 = c;
}

static void tx16(uint16_t v) {
  tx((uint8_t)v);
  tx((uint8_t)(v >> 8));
}

static void tx32(uint32_t v) {
  tx16((uint16_t)v);
  tx16((uint16_t)(v >> 16));
}

// ---- PWM (analogWrite of the Arduino core) ----------------------------------------------------------
static void analog_write(uint8_t pin, uint8_t v) {
  volatile uint8_t* ocr;
  volatile uint8_t* tccr;
  uint8_t com, bit;
  volatile uint8_t* port;
  switch (pin) {
    case 9: ocr = &OCR1AL; tccr = &TCCR1A; com = 1 << COM1A1; port = &PORTB; bit = 1 << 1; break;
    case 10: ocr = &OCR1BL; tccr = &TCCR1A; com = 1 << COM1B1; port = &PORTB; bit = 1 << 2; break;
    case 5: ocr = &OCR0B; tccr = &TCCR0A; com = 1 << COM0B1; port = &PORTD; bit = 1 << 5; break;
    default: ocr = &OCR0A; tccr = &TCCR0A; com = 1 << COM0A1; port = &PORTD; bit = 1 << 6; break;
  }
  if (v == 0 || v == 255) {
    *tccr &= (uint8_t)~com;
    if (v) *port |= bit;
    else *port &= (uint8_t)~bit;
  } else {
    *ocr = v;
    *tccr |= com;
  }
}

// ---- encoders, index, Geiger ---------------------------------------------------------------------
static volatile int32_t enc_count[2];
static volatile uint8_t enc_state[2];
static volatile uint16_t quad_errors;
static volatile uint16_t index_falls, geiger_falls;
static volatile uint8_t last_pinb;

// Gray-code transition table indexed by (previous AB << 2) | current AB with A as the high bit: +1 for
// 00→10→11→01→00 (A leads B), −1 backwards, 0 no change, 2 both changed.
static const int8_t kQuad[16] = {0, -1, 1, 2, 1, 0, 2, -1, -1, 2, 0, 1, 2, 1, -1, 0};

static void encoder_update(uint8_t side) {
  const uint8_t d = PIND;
  const uint8_t a = side == 0 ? (d >> 2) & 1 : (d >> 3) & 1;
  const uint8_t b = side == 0 ? (d >> 4) & 1 : (d >> 7) & 1;
  const uint8_t now = (uint8_t)((a << 1) | b);
  const int8_t step = kQuad[(enc_state[side] << 2) | now];
  enc_state[side] = now;
  if (step == 2) ++quad_errors;
  else enc_count[side] += step;
}

ISR(INT0_vect) { encoder_update(0); }
ISR(INT1_vect) { encoder_update(1); }
ISR(PCINT2_vect) {
  encoder_update(0);
  encoder_update(1);
}
ISR(PCINT0_vect) {
  const uint8_t b = PINB;
  const uint8_t fell = (uint8_t)(last_pinb & ~b);
  last_pinb = b;
  if (fell & (1 << 0)) ++index_falls;
  if (fell & (1 << 5)) ++geiger_falls;
}

// ---- ADC ---------------------------------------------------------------------------------------------
static uint16_t analog_read(uint8_t ch) {
  ADMUX = (uint8_t)((1 << REFS0) | (ch & 7));
  ADCSRA |= (1 << ADSC);
  while (ADCSRA & (1 << ADSC)) {
  }
  const uint8_t lo = ADCL;
  const uint8_t hi = ADCH;
  return (uint16_t)((hi << 8) | lo);
}

// ---- TWI master ---------------------------------------------------------------------------------------
// Each bus operation is started with TWIE set and waited for by a flag the TWI interrupt sets (the ISR
// turns TWIE off again, leaving TWINT and the status for the main code). Plain polling of TWINT does not
// work in simavr 1.6: TWINT is a "sticky" flag there and writing 1 to it does not clear it.
static volatile uint8_t twi_flag;
ISR(TWI_vect) {
  twi_flag = 1;
  TWCR = (uint8_t)(TWCR & ~((1 << TWIE) | (1 << TWINT)));  // writing TWINT = 0 leaves it set
}

static uint8_t twi_go(uint8_t bits) {
  twi_flag = 0;
  TWCR = (uint8_t)(bits | (1 << TWINT) | (1 << TWEN) | (1 << TWIE));
  uint16_t guard = 0;
  while (!twi_flag) {
    if (++guard == 0) return 0;  // no answer at all
  }
  return TWSR & 0xF8;
}

static uint8_t twi_start(uint8_t expect) {
  const uint8_t s = twi_go(1 << TWSTA);
  return s == expect ? 0 : (s ? s : 0xFF);
}

// simavr 1.6 reports SLA+W as "data transmitted" (0x28 ACK / 0x30 NACK) instead of 0x18 / 0x20, because
// writing the address to TWDR also marks a data byte as pending; Wire's ISR treats 0x18 and 0x28 alike.
static uint8_t twi_send(uint8_t byte, uint8_t expect) {
  TWDR = byte;
  uint8_t s = twi_go(0);
  if (expect == 0x18 && s == 0x28) s = 0x18;
  if (expect == 0x18 && s == 0x30) s = 0x20;
  return s == expect ? 0 : (s ? s : 0xFF);
}

static void twi_stop(void) { TWCR = (1 << TWINT) | (1 << TWSTO) | (1 << TWEN); }

static uint8_t twi_read_regs(uint8_t addr, uint8_t reg, uint8_t* out, uint8_t n) {
  uint8_t st = twi_start(0x08);
  if (!st) st = twi_send((uint8_t)(addr << 1), 0x18);
  if (!st) st = twi_send(reg, 0x28);
  if (!st) st = twi_start(0x10);  // repeated start
  if (!st) st = twi_send((uint8_t)((addr << 1) | 1), 0x40);
  for (uint8_t i = 0; !st && i < n; ++i) {
    const uint8_t last = (uint8_t)(i + 1 == n);
    const uint8_t s = twi_go(last ? 0 : (1 << TWEA));
    if (s != (last ? 0x58 : 0x50)) {
      st = s ? s : 0xFF;
      break;
    }
    out[i] = TWDR;
  }
  twi_stop();
  return st;
}

static uint8_t twi_write_reg(uint8_t addr, uint8_t reg, uint8_t value) {
  uint8_t st = twi_start(0x08);
  if (!st) st = twi_send((uint8_t)(addr << 1), 0x18);
  if (!st) st = twi_send(reg, 0x28);
  if (!st) st = twi_send(value, 0x28);
  twi_stop();
  return st;
}

static uint8_t twi_probe(uint8_t addr) {
  uint8_t st = twi_start(0x08);
  if (!st) st = twi_send((uint8_t)(addr << 1), 0x18);
  twi_stop();
  return st;
}

// ---- set-up and the command loop ----------------------------------------------------------------------
static void setup(void) {
  // UART 115200: U2X, UBRR = 16 (as HardwareSerial::begin at 16 MHz).
  UCSR0A = 1 << U2X0;
  UBRR0H = 0;
  UBRR0L = 16;
  UCSR0C = (1 << UCSZ01) | (1 << UCSZ00);
  UCSR0B = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
  // Timer0: fast PWM, /64, overflow interrupt. Timer1: 8-bit phase-correct PWM, /64.
  TCCR0A = (1 << WGM01) | (1 << WGM00);
  TCCR0B = (1 << CS01) | (1 << CS00);
  TIMSK0 = 1 << TOIE0;
  TCCR1A = 1 << WGM10;
  TCCR1B = (1 << CS11) | (1 << CS10);
  // Bridge pins D5, D6 (PD5, PD6), D9, D10 (PB1, PB2) and STEP/DIR D11, D12 (PB3, PB4) as outputs, low.
  DDRD |= (1 << 5) | (1 << 6);
  DDRB |= (1 << 1) | (1 << 2) | (1 << 3) | (1 << 4);
  // Encoder inputs D2, D3, D4, D7 plain inputs; D8, D13 inputs with pull-up.
  PORTB |= (1 << 0) | (1 << 5);
  last_pinb = PINB;
  enc_state[0] = (uint8_t)((((PIND >> 2) & 1) << 1) | ((PIND >> 4) & 1));
  enc_state[1] = (uint8_t)((((PIND >> 3) & 1) << 1) | ((PIND >> 7) & 1));
  EICRA = (1 << ISC00) | (1 << ISC10);  // INT0, INT1 on any change
  EIMSK = (1 << INT0) | (1 << INT1);
  PCMSK2 = (1 << PCINT20) | (1 << PCINT23);
  PCMSK0 = (1 << PCINT0) | (1 << PCINT5);
  PCICR = (1 << PCIE0) | (1 << PCIE2);
  // ADC: enabled, /128 (125 kHz).
  ADCSRA = (1 << ADEN) | (1 << ADPS2) | (1 << ADPS1) | (1 << ADPS0);
  // TWI 400 kHz: TWBR = (16 MHz / 400 kHz − 16) / 2 = 12.
  TWSR = 0;
  TWBR = 12;
  TWCR = 1 << TWEN;
  sei();
}

int main(void) {
  setup();
  uint32_t loops = 0;
  for (;;) {
    __asm__ __volatile__("wdr");
    ++loops;
    const int c = rx_get();
    if (c < 0) continue;
    switch (c) {
      case 'G':
        tx('g');
        tx32(loops);
        tx16(rx_overflows);
        break;
      case 'X': {
        uint16_t n = rx_wait();
        n |= (uint16_t)(rx_wait() << 8);
        while (n--) tx(rx_wait());
        break;
      }
      case 'P': {
        const uint8_t d9 = rx_wait(), d10 = rx_wait(), d5 = rx_wait(), d6 = rx_wait();
        analog_write(9, d9);
        analog_write(10, d10);
        analog_write(5, d5);
        analog_write(6, d6);
        tx('p');
        break;
      }
      case 'A':
        tx('a');
        for (uint8_t ch = 0; ch < 4; ++ch) tx16(analog_read(ch));
        break;
      case 'C': {
        cli();
        const int32_t l = enc_count[0], r = enc_count[1];
        const uint16_t q = quad_errors, ix = index_falls, g = geiger_falls;
        sei();
        tx('c');
        tx32((uint32_t)l);
        tx32((uint32_t)r);
        tx16(q);
        tx16(ix);
        tx16(g);
        break;
      }
      case 'S': {
        const uint8_t n = rx_wait(), dir = rx_wait();
        if (dir) PORTB |= 1 << 4;
        else PORTB &= (uint8_t)~(1 << 4);
        for (uint8_t i = 0; i < n; ++i) {
          PORTB |= 1 << 3;
          delay_us(500);
          PORTB &= (uint8_t)~(1 << 3);
          delay_us(500);
        }
        tx('s');
        break;
      }
      case 'T': {
        const uint8_t addr = rx_wait(), reg = rx_wait();
        uint8_t n = rx_wait();
        if (n > 16) n = 16;
        uint8_t buf[16] = {0};
        const uint8_t st = twi_read_regs(addr, reg, buf, n);
        tx('t');
        tx(st);
        for (uint8_t i = 0; i < n; ++i) tx(buf[i]);
        break;
      }
      case 'U': {
        const uint8_t addr = rx_wait(), reg = rx_wait(), v = rx_wait();
        const uint8_t st = twi_write_reg(addr, reg, v);
        tx('u');
        tx(st);
        break;
      }
      case 'N': {
        const uint8_t st = twi_probe(rx_wait());
        tx('n');
        tx(st);
        break;
      }
      case 'M':
        tx('m');
        tx32(micros());
        break;
      default: break;
    }
  }
}
