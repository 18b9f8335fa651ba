#include "hil/avr.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cxxabi.h>
#include <fstream>
#include <map>
#include <mutex>
#include <queue>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
extern "C" {
#include <avr_adc.h>
#include <avr_extint.h>
#include <avr_ioport.h>
#include <avr_twi.h>
#include <avr_uart.h>
#include <avr_watchdog.h>
#include <sim_avr.h>
#include <sim_cycle_timers.h>
#include <sim_elf.h>
#include <sim_io.h>
#include <sim_irq.h>
}
#pragma GCC diagnostic pop

namespace hil {

namespace {

constexpr size_t kLogKeep = 64;

// A no-op sleep: simavr's raw callback would usleep() to keep the simulation at wall-clock speed.
void no_sleep(avr_t*, avr_cycle_count_t) {}

bool read_prefix(const std::string& path, unsigned char* buf, size_t n) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  f.read(reinterpret_cast<char*>(buf), static_cast<std::streamsize>(n));
  return static_cast<size_t>(f.gcount()) == n;
}

std::string trim_newlines(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

static_assert(Avr::kTwiStart == TWI_COND_START && Avr::kTwiStop == TWI_COND_STOP && Avr::kTwiAddr == TWI_COND_ADDR &&
                  Avr::kTwiAck == TWI_COND_ACK && Avr::kTwiWrite == TWI_COND_WRITE && Avr::kTwiRead == TWI_COND_READ,
              "TWI message bits differ from simavr's");

}  // namespace

struct Avr::Impl {
  avr_t* avr = nullptr;
  elf_firmware_t fw{};

  struct Event {
    uint64_t cycle;
    uint64_t seq;
    std::function<void()> fn;
  };
  struct Later {
    bool operator()(const Event& a, const Event& b) const {
      return a.cycle != b.cycle ? a.cycle > b.cycle : a.seq > b.seq;
    }
  };
  std::priority_queue<Event, std::vector<Event>, Later> events;
  uint64_t event_seq = 0;
  bool in_timer = false;
  uint64_t armed_cycle = 0;  // cycle the simavr timer is set for; 0 = not armed

  // Output pin watchers: one holder per (port, bit) so that the C trampoline gets a stable pointer.
  struct PinWatch {
    std::vector<std::function<void(bool)>> fns;
  };
  std::map<int, std::unique_ptr<PinWatch>> pin_watch;
  uint8_t ext_mask[3] = {0, 0, 0};  // ports B, C, D
  uint8_t ext_value[3] = {0, 0, 0};

  std::vector<std::function<void(uint8_t)>> uart_out;
  bool uart_xoff = false;
  std::vector<std::function<void(uint32_t)>> twi_out;
  // Bit-rate timing of the TWI (AvrParams::twi_bit_rate_timing): simavr's module, the cycle its state
  // timer was last moved to, the end of the STOP condition on the bus and a counter that invalidates a
  // pending release of TWSTO when the firmware writes TWCR again.
  avr_twi_t* twi = nullptr;
  uint64_t twi_retimed_when = 0;
  uint64_t stop_end = 0;
  uint64_t stop_seq = 0;
  std::vector<std::function<void(uint64_t)>> wdr_fns;
  uint64_t wdr_count = 0, last_wdr = 0;
  uint32_t resets = 0;
  bool initialised = false;

  std::vector<std::pair<uint32_t, std::string>> symbols;
  std::vector<AvrLogLine> log;
  uint64_t log_count = 0;
  bool log_to_stderr = false;

  // An I/O module of our own, first in simavr's list: it sees every ioctl (the WDR instruction's) before
  // the watchdog does and passes it on, and its reset() tells us that avr_reset() cleared the cycle timers.
  struct Probe {
    avr_io_t io;  // first member: simavr's avr_io_t* is also a Probe*
    Impl* self;
  } probe{};

  // --- simavr's process-wide logger, routed to the chip each line names
  static std::mutex& registry_mutex() {
    static std::mutex m;
    return m;
  }
  static std::map<const avr_t*, Impl*>& registry() {
    static std::map<const avr_t*, Impl*> r;
    return r;
  }
  static std::string*& loader_messages() {
    thread_local std::string* p = nullptr;
    return p;
  }
  static void route_log(avr_t* avr, const int level, const char* format, va_list ap) {
    if (level > LOG_WARNING || level == LOG_OUTPUT) return;  // traces and console output are not kept
    char buf[512];
    std::vsnprintf(buf, sizeof buf, format, ap);
    if (avr == nullptr) {  // the ELF loader's messages
      if (std::string* m = loader_messages()) {
        if (!m->empty()) *m += "; ";
        *m += trim_newlines(buf);
      }
      return;
    }
    Impl* self = nullptr;
    {
      std::lock_guard<std::mutex> lock(registry_mutex());
      auto it = registry().find(avr);
      if (it != registry().end()) self = it->second;
    }
    if (self) self->add_log(level, buf);
  }
  static void install_logger() {
    static std::once_flag once;
    std::call_once(once, [] { avr_global_logger_set(&Impl::route_log); });
  }

  void add_log(int level, const char* text) {
    ++log_count;
    if (log.size() >= kLogKeep) log.erase(log.begin());
    log.push_back({avr ? static_cast<uint64_t>(avr->cycle) : 0, level, trim_newlines(text)});
    if (log_to_stderr) std::fprintf(stderr, "simavr: %s\n", log.back().text.c_str());
  }

  // --- the event timer
  static avr_cycle_count_t on_timer(avr_t* avr, avr_cycle_count_t, void* param) {
    Impl* self = static_cast<Impl*>(param);
    self->in_timer = true;
    self->armed_cycle = 0;
    while (!self->events.empty() && self->events.top().cycle <= avr->cycle) {
      Event e = self->events.top();
      self->events.pop();
      e.fn();
    }
    self->in_timer = false;
    if (self->events.empty()) return 0;
    uint64_t next = self->events.top().cycle;
    if (next <= avr->cycle) next = avr->cycle + 1;
    self->armed_cycle = next;
    return next;
  }

  void arm() {
    if (in_timer || events.empty()) return;
    const uint64_t next = events.top().cycle;
    if (armed_cycle != 0 && armed_cycle <= next) return;
    const uint64_t now = avr->cycle;
    const uint64_t rel = next > now ? next - now : 0;
    avr_cycle_timer_register(avr, rel, &Impl::on_timer, this);
    armed_cycle = now + rel;
  }

  void push_event(uint64_t at_cycle, std::function<void()> fn) {
    events.push(Event{at_cycle, event_seq++, std::move(fn)});
    arm();
  }

  uint64_t scl_cycles() const {
    if (!twi) return 0;
    static const uint32_t kPrescale[4] = {1, 4, 16, 64};
    return 16u + 2u * static_cast<uint64_t>(avr->data[twi->r_twbr]) * kPrescale[avr_regbit_get(avr, twi->twps) & 3];
  }

  // Runs after simavr's own TWCR handler (simavr's muxer calls the handlers in the order registered): moves
  // the TWI state timer that handler just armed to the bus time of what was requested, and keeps TWSTO set
  // while a requested STOP is on the bus (simavr clears it at once).
  static void on_twcr_write(avr_t* avr, avr_io_addr_t, uint8_t v, void* param) {
    Impl* self = static_cast<Impl*>(param);
    avr_twi_t* p = self->twi;
    const uint64_t now = avr->cycle;
    const uint64_t scl = self->scl_cycles();
    const uint8_t sto = static_cast<uint8_t>(1u << p->twsto.bit), sta = static_cast<uint8_t>(1u << p->twsta.bit);
    ++self->stop_seq;  // this write replaced the register: a TWSTO still held is the firmware's value now
    if ((v & sto) && !(v & sta) && !(avr->data[p->r_twcr] & sto)) {
      self->stop_end = now + scl;
      avr->data[p->r_twcr] = static_cast<uint8_t>(avr->data[p->r_twcr] | sto);
      const uint64_t seq = self->stop_seq;
      const uint16_t reg = p->r_twcr;
      self->push_event(self->stop_end, [self, seq, reg, sto] {
        if (self->stop_seq == seq) self->avr->data[reg] = static_cast<uint8_t>(self->avr->data[reg] & ~sto);
      });
    }
    for (avr_cycle_timer_slot_p t = avr->cycle_timers.timer; t; t = t->next) {
      if (t->param != p) continue;
      if (t->when == self->twi_retimed_when) break;  // moved at an earlier write, still pending
      constexpr uint8_t kStart = 0x08, kRepeatedStart = 0x10;  // TWSR codes (datasheet Table 22-2)
      const bool start = p->next_twstate == kStart || p->next_twstate == kRepeatedStart;
      const uint64_t at = start ? std::max(now, self->stop_end) + scl : now + 9 * scl;
      const avr_cycle_timer_t fn = t->timer;
      avr_cycle_timer_register(avr, at - now, fn, p);  // cancels simavr's slot first
      self->twi_retimed_when = at;
      break;
    }
  }

  static avr_twi_t* find_twi(avr_t* avr) {
    for (avr_io_t* io = avr->io_port; io; io = io->next)
      if (io->kind && std::strcmp(io->kind, "twi") == 0) return reinterpret_cast<avr_twi_t*>(io);
    return nullptr;
  }

  // --- IRQ trampolines
  static void on_pin(avr_irq_t*, uint32_t value, void* param) {
    for (auto& fn : static_cast<PinWatch*>(param)->fns) fn(value != 0);
  }
  static void on_uart(avr_irq_t*, uint32_t value, void* param) {
    for (auto& fn : static_cast<Impl*>(param)->uart_out) fn(static_cast<uint8_t>(value));
  }
  static void on_xoff(avr_irq_t*, uint32_t value, void* param) { static_cast<Impl*>(param)->uart_xoff = value != 0; }
  static void on_xon(avr_irq_t*, uint32_t value, void* param) {
    if (value) static_cast<Impl*>(param)->uart_xoff = false;
  }
  static void on_twi(avr_irq_t*, uint32_t value, void* param) {
    for (auto& fn : static_cast<Impl*>(param)->twi_out) fn(value);
  }
  static Impl* from_probe(avr_io_t* io) { return reinterpret_cast<Probe*>(io)->self; }
  static int probe_ioctl(avr_io_t* io, uint32_t ctl, void*) {
    if (ctl == AVR_IOCTL_WATCHDOG_RESET) {
      Impl* self = from_probe(io);
      ++self->wdr_count;
      self->last_wdr = self->avr->cycle;
      for (auto& fn : self->wdr_fns) fn(self->avr->cycle);
    }
    return -1;  // not handled: the next module (the watchdog) still gets it
  }
  static void probe_reset(avr_io_t* io) {
    Impl* self = from_probe(io);
    if (self->initialised) ++self->resets;
    self->armed_cycle = 0;
    self->twi_retimed_when = 0;  // the reset cleared simavr's timers and the TWI registers
    self->stop_end = 0;
    ++self->stop_seq;
  }

  static int port_index(char port) {
    if (port == 'B') return 0;
    if (port == 'C') return 1;
    if (port == 'D') return 2;
    return -1;
  }
};

Avr::Avr(const std::string& elf_path, const AvrParams& params) : params_(params), impl_(std::make_unique<Impl>()) {
  if (params.frequency_hz == 0 || params.vcc_mv == 0)
    throw std::invalid_argument("hil::Avr: frequency_hz and vcc_mv must be > 0");
  Impl::install_logger();
  impl_->log_to_stderr = params.log_to_stderr;

  // Check the file ourselves first: simavr's loader gives poor messages (or none) for a wrong file.
  unsigned char hdr[20];
  {
    std::ifstream f(elf_path, std::ios::binary);
    if (!f) throw FirmwareError("firmware " + elf_path + ": no such file (build it with `cmake --build <dir> --target firmware`)");
  }
  if (!read_prefix(elf_path, hdr, sizeof hdr) || std::memcmp(hdr, "\x7f" "ELF", 4) != 0)
    throw FirmwareError("firmware " + elf_path + ": not an ELF file");
  const unsigned machine = hdr[5] == 2 ? (hdr[18] << 8 | hdr[19]) : (hdr[18] | hdr[19] << 8);
  if (hdr[4] != 1 || machine != 83)  // ELFCLASS32, EM_AVR
    throw FirmwareError("firmware " + elf_path + ": not an AVR executable (ELF machine " + std::to_string(machine) + ")");

  std::string loader;
  Impl::loader_messages() = &loader;
  const int rc = elf_read_firmware(elf_path.c_str(), &impl_->fw);
  Impl::loader_messages() = nullptr;
  if (rc != 0) throw FirmwareError("firmware " + elf_path + ": simavr cannot load it" + (loader.empty() ? "" : ": " + loader));
  if (impl_->fw.flashsize == 0 || impl_->fw.flash == nullptr)
    throw FirmwareError("firmware " + elf_path + ": has no code (.text is empty)");

  impl_->avr = avr_make_mcu_by_name(params.mcu.c_str());
  if (!impl_->avr) throw FirmwareError("simavr has no core named " + params.mcu);
  {
    std::lock_guard<std::mutex> lock(Impl::registry_mutex());
    Impl::registry()[impl_->avr] = impl_.get();
  }
  avr_t* avr = impl_->avr;
  avr_init(avr);
  // An Arduino elf carries no .mmcu section: the clock and the analog references are ours to set.
  impl_->fw.frequency = params.frequency_hz;
  impl_->fw.vcc = impl_->fw.avcc = impl_->fw.aref = params.vcc_mv;
  avr_load_firmware(avr, &impl_->fw);
  avr->frequency = params.frequency_hz;
  avr->vcc = avr->avcc = avr->aref = params.vcc_mv;
  avr->sleep = &no_sleep;
  avr->log = LOG_WARNING;
  // INT0/INT1 reset to low-level triggering, and simavr then polls a low pin on every cycle (a 16-byte poll
  // context, freed only when the pin goes high): an encoder line that rests low from the start costs a
  // callback per cycle and leaks the context at the end. The firmware configures both for any change, so
  // the level-trigger emulation is switched off (a low level then acts as a falling edge). avr_reset()
  // (a watchdog reset) switches it on again until the pins next go high; that poll ends with the next edge.
  avr_extint_set_strict_lvl_trig(avr, 0, 0);
  avr_extint_set_strict_lvl_trig(avr, 1, 0);

  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), &Impl::on_uart, impl_.get());
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), &Impl::on_xoff, impl_.get());
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), &Impl::on_xon, impl_.get());
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT), &Impl::on_twi, impl_.get());
  impl_->twi = Impl::find_twi(avr);
  if (!impl_->twi) throw FirmwareError("simavr's " + params.mcu + " has no TWI module");
  if (params.twi_bit_rate_timing) avr_register_io_write(avr, impl_->twi->r_twcr, &Impl::on_twcr_write, impl_.get());

#if ELF_SYMBOLS
  for (uint32_t i = 0; i < impl_->fw.symbolcount; ++i) {
    const avr_symbol_t* sym = impl_->fw.symbol[i];
    if (sym->addr >= impl_->fw.flashsize) continue;  // data (0x800000 +) and beyond the code
    const size_t len = std::strlen(sym->symbol);
    if (len > 4 && std::strncmp(sym->symbol, "__", 2) == 0 && std::strcmp(sym->symbol + len - 2, "__") == 0)
      continue;  // linker constants such as __DATA_REGION_LENGTH__, not code
    int status = 0;
    char* d = abi::__cxa_demangle(sym->symbol, nullptr, nullptr, &status);
    impl_->symbols.emplace_back(sym->addr, status == 0 && d ? std::string(d) : std::string(sym->symbol));
    std::free(d);
  }
  std::sort(impl_->symbols.begin(), impl_->symbols.end());
#endif
  impl_->probe.self = impl_.get();
  impl_->probe.io.kind = "georover-hil-probe";
  impl_->probe.io.ioctl = &Impl::probe_ioctl;
  impl_->probe.io.reset = &Impl::probe_reset;
  avr_register_io(avr, &impl_->probe.io);
  impl_->initialised = true;
}

Avr::~Avr() {
  if (!impl_ || !impl_->avr) return;
  {
    std::lock_guard<std::mutex> lock(Impl::registry_mutex());
    Impl::registry().erase(impl_->avr);
  }
  avr_t* avr = impl_->avr;
  avr_terminate(avr);
  // simavr 1.6's avr_terminate frees the I/O modules' IRQs but not the per-register ones nor those embedded
  // in the core (the interrupt table, the vectors): free them (names, hooks), then the pool itself. Any
  // other allocated IRQ array is left alone (only its first element may be freed; none should remain).
  for (int a = 0; a < MAX_IOs; ++a) {  // avr_iomem_getirq's 9-IRQ arrays (allocated, one per register)
    if (avr->io[a].irq) avr_free_irq(avr->io[a].irq, 9);
    avr->io[a].irq = nullptr;
  }
  for (int i = 0; i < avr->irq_pool.count; ++i) {
    avr_irq_t* irq = avr->irq_pool.irq[i];
    if (irq && !(irq->flags & IRQ_FLAG_ALLOC)) avr_free_irq(irq, 1);
  }
  std::free(avr->irq_pool.irq);
  avr->irq_pool.irq = nullptr;
  avr->irq_pool.count = 0;
  std::free(avr);
  std::free(impl_->fw.flash);
  std::free(impl_->fw.eeprom);
  std::free(impl_->fw.fuse);
  std::free(impl_->fw.lockbits);
#if ELF_SYMBOLS
  if (impl_->fw.symbol) {
    for (uint32_t i = 0; i < impl_->fw.symbolcount; ++i) std::free(impl_->fw.symbol[i]);
    std::free(impl_->fw.symbol);
  }
#endif
}

uint64_t Avr::cycle() const { return impl_->avr->cycle; }

uint64_t Avr::cycle_at(double t_s) const {
  if (!(t_s > 0)) return 0;
  return static_cast<uint64_t>(std::llround(t_s * static_cast<double>(params_.frequency_hz)));
}

bool Avr::halted() const {
  const int s = impl_->avr->state;
  return s == cpu_Crashed || s == cpu_Done;
}

bool Avr::sleeping() const { return impl_->avr->state == cpu_Sleeping; }

std::string Avr::state_name() const {
  switch (impl_->avr->state) {
    case cpu_Limbo: return "limbo";
    case cpu_Stopped: return "stopped";
    case cpu_Running: return "running";
    case cpu_Sleeping: return "sleeping";
    case cpu_Step: return "step";
    case cpu_StepDone: return "step-done";
    case cpu_Done: return "done";
    case cpu_Crashed: return "crashed";
    default: return "unknown";
  }
}

uint32_t Avr::pc() const { return impl_->avr->pc; }

uint32_t Avr::resets() const { return impl_->resets; }

bool Avr::run_until(uint64_t target_cycle) {
  avr_t* avr = impl_->avr;
  // A boundary event, so that a sleeping core (which jumps to the next timer) stops on time.
  if (avr->cycle < target_cycle) schedule(target_cycle, [] {});
  while (avr->cycle < target_cycle) {
    if (impl_->armed_cycle == 0) impl_->arm();  // after a reset simavr has dropped our timer
    const int s = avr_run(avr);
    if (s == cpu_Crashed || s == cpu_Done) return false;
  }
  return !halted();
}

void Avr::schedule(uint64_t at_cycle, std::function<void()> fn) { impl_->push_event(at_cycle, std::move(fn)); }

size_t Avr::pending_events() const { return impl_->events.size(); }

uint8_t Avr::data(uint16_t address) const {
  if (address > impl_->avr->ramend) return 0;
  return impl_->avr->data[address];
}

void Avr::set_input(char port, int bit, bool level) {
  const int pi = Impl::port_index(port);
  if (pi < 0 || bit < 0 || bit > 7) throw std::invalid_argument(std::string("hil::Avr::set_input: bad pin ") + port + std::to_string(bit));
  const uint8_t m = static_cast<uint8_t>(1u << bit);
  impl_->ext_mask[pi] |= m;
  impl_->ext_value[pi] = static_cast<uint8_t>(level ? impl_->ext_value[pi] | m : impl_->ext_value[pi] & ~m);
  avr_ioport_external_t e{};
  e.name = static_cast<unsigned long>(port);
  e.mask = impl_->ext_mask[pi];
  e.value = impl_->ext_value[pi];
  avr_ioctl(impl_->avr, AVR_IOCTL_IOPORT_SET_EXTERNAL(port), &e);
  avr_raise_irq(avr_io_getirq(impl_->avr, AVR_IOCTL_IOPORT_GETIRQ(port), bit), level ? 1 : 0);
}

void Avr::watch_output(char port, int bit, std::function<void(bool)> fn) {
  const int pi = Impl::port_index(port);
  if (pi < 0 || bit < 0 || bit > 7) throw std::invalid_argument(std::string("hil::Avr::watch_output: bad pin ") + port + std::to_string(bit));
  auto& w = impl_->pin_watch[pi * 8 + bit];
  if (!w) {
    w = std::make_unique<Impl::PinWatch>();
    avr_irq_register_notify(avr_io_getirq(impl_->avr, AVR_IOCTL_IOPORT_GETIRQ(port), bit), &Impl::on_pin, w.get());
  }
  w->fns.push_back(std::move(fn));
}

void Avr::set_adc_mv(int channel, uint32_t millivolts) {
  if (channel < 0 || channel > 7) throw std::invalid_argument("hil::Avr::set_adc_mv: channel must be 0..7");
  avr_raise_irq(avr_io_getirq(impl_->avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + channel), millivolts);
}

void Avr::uart_send(uint8_t byte) {
  avr_raise_irq(avr_io_getirq(impl_->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT), byte);
}

void Avr::on_uart_output(std::function<void(uint8_t)> fn) { impl_->uart_out.push_back(std::move(fn)); }

bool Avr::uart_rx_full() const { return impl_->uart_xoff; }

uint64_t Avr::uart_cycles_per_byte() const {
  const uint8_t* d = impl_->avr->data;
  if (!(d[reg::kUcsr0B] & (1u << 4))) return 0;  // RXEN0 off
  const uint32_t ubrr = d[reg::kUbrr0L] | (static_cast<uint32_t>(d[reg::kUbrr0H] & 0x0F) << 8);
  const bool u2x = d[reg::kUcsr0A] & (1u << 1);
  static const int kDataBits[8] = {5, 6, 7, 8, 8, 8, 8, 9};
  const int ucsz = ((d[reg::kUcsr0C] >> 1) & 3) | ((d[reg::kUcsr0B] & (1u << 2)) ? 4 : 0);
  const int stop = (d[reg::kUcsr0C] & (1u << 3)) ? 2 : 1;
  const uint64_t per_bit = static_cast<uint64_t>(ubrr + 1) * 8u * (u2x ? 1u : 2u);
  return per_bit * static_cast<uint64_t>(1 + kDataBits[ucsz] + 1 + stop);
}

void Avr::on_twi_output(std::function<void(uint32_t)> fn) { impl_->twi_out.push_back(std::move(fn)); }

void Avr::twi_reply(uint32_t message) {
  avr_raise_irq(avr_io_getirq(impl_->avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT), message);
}

uint64_t Avr::twi_scl_cycles() const { return impl_->scl_cycles(); }

uint32_t Avr::twi_message(uint8_t msg, uint8_t addr, uint8_t data) { return avr_twi_irq_msg(msg, addr, data); }

uint64_t Avr::wdr_count() const { return impl_->wdr_count; }
uint64_t Avr::last_wdr_cycle() const { return impl_->last_wdr; }
void Avr::on_wdr(std::function<void(uint64_t)> fn) { impl_->wdr_fns.push_back(std::move(fn)); }

const std::vector<std::pair<uint32_t, std::string>>& Avr::code_symbols() const { return impl_->symbols; }

bool Avr::read_flash(uint32_t address, uint8_t* dst, size_t n) const {
  const avr_t* avr = impl_->avr;
  if (!avr || !avr->flash || static_cast<uint64_t>(address) + n > static_cast<uint64_t>(avr->flashend) + 1) return false;
  std::memcpy(dst, avr->flash + address, n);
  return true;
}

std::string Avr::symbol_at(uint32_t address) const {
  const auto& v = impl_->symbols;
  auto it = std::upper_bound(v.begin(), v.end(), address, [](uint32_t a, const std::pair<uint32_t, std::string>& s) { return a < s.first; });
  if (it == v.begin()) return "";
  return std::prev(it)->second;
}

uint32_t Avr::top_return_address() const {
  const avr_t* avr = impl_->avr;
  const uint32_t sp = avr->data[0x5D] | static_cast<uint32_t>(avr->data[0x5E]) << 8;
  if (sp + 2 > avr->ramend) return 0;
  return (static_cast<uint32_t>(avr->data[sp + 1]) << 8 | avr->data[sp + 2]) * 2u;  // pushed high byte first
}

const std::vector<AvrLogLine>& Avr::log() const { return impl_->log; }
uint64_t Avr::log_count() const { return impl_->log_count; }

}  // namespace hil
