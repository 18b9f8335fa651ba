#include "hil/uart_link.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hil {

UartLink::UartLink(Avr& avr, const UartLinkParams& p) : avr_(avr) {
  if (!(p.host_baud > 0) || !std::isfinite(p.host_baud) || p.bits_per_byte < 1)
    throw std::invalid_argument("hil::UartLink: host_baud must be > 0 and bits_per_byte >= 1");
  host_cycles_per_byte_ = static_cast<uint64_t>(
      std::ceil(static_cast<double>(avr.frequency_hz()) * p.bits_per_byte / p.host_baud));
  avr_.on_uart_output([this](uint8_t b) {
    ++received_;
    if (receive_) receive_(b, avr_.cycle());
  });
}

uint64_t UartLink::interval_cycles() const { return std::max(host_cycles_per_byte_, avr_.uart_cycles_per_byte()); }

void UartLink::on_receive(std::function<void(uint8_t, uint64_t)> fn) { receive_ = std::move(fn); }

void UartLink::send(const uint8_t* data, size_t n) {
  queue_.insert(queue_.end(), data, data + n);
  kick();
}

void UartLink::kick() {
  if (scheduled_ || queue_.empty()) return;
  uint64_t at = avr_.cycle();
  if (have_sent_) at = std::max(at, last_sent_cycle_ + interval_cycles());
  scheduled_ = true;
  avr_.schedule(at, [this] { pump(); });
}

void UartLink::pump() {
  scheduled_ = false;
  if (queue_.empty()) return;
  const uint64_t now = avr_.cycle();
  const uint64_t wait = avr_.uart_cycles_per_byte() == 0 ? host_cycles_per_byte_ : 0;  // receiver still off
  if (wait != 0 || avr_.uart_rx_full()) {
    scheduled_ = true;
    avr_.schedule(now + interval_cycles(), [this] { pump(); });
    return;
  }
  avr_.uart_send(queue_.front());
  queue_.pop_front();
  ++sent_;
  last_sent_cycle_ = now;
  have_sent_ = true;
  if (!queue_.empty()) {
    scheduled_ = true;
    avr_.schedule(now + interval_cycles(), [this] { pump(); });
  }
}

}  // namespace hil
