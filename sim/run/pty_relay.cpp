#include "sim/run/pty_relay.h"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace sim {

PtyRelay::PtyRelay() {
  char name[128] = {0};
  termios raw{};
  ::cfmakeraw(&raw);
  if (::openpty(&master_, &slave_keep_, name, &raw, nullptr) != 0)
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  slave_path_ = name;
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_keep_, F_SETFD, FD_CLOEXEC);
}

PtyRelay::~PtyRelay() {
  if (master_ >= 0) ::close(master_);
  if (slave_keep_ >= 0) ::close(slave_keep_);
}

void PtyRelay::receive(uint8_t byte, double) { out_.push_back(byte); }

void PtyRelay::flush_out() {
  size_t done = 0;
  while (done < out_.size()) {
    const ssize_t w = ::write(master_, out_.data() + done, out_.size() - done);
    if (w > 0) {
      done += size_t(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    // EAGAIN: the client is not reading and the kernel's buffer is full — the rest is lost, as in a UART.
    dropped_ += out_.size() - done;
    break;
  }
  to_client_ += done;
  out_.clear();
}

void PtyRelay::advance(double) {
  flush_out();
  uint8_t buf[512];
  for (;;) {
    const ssize_t n = ::read(master_, buf, sizeof buf);
    if (n > 0) {
      in_.insert(in_.end(), buf, buf + n);
      from_client_ += uint64_t(n);
      continue;
    }
    break;  // EAGAIN: nothing more now (the relay's own slave descriptor keeps EIO away when no client is open)
  }
}

void PtyRelay::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), in_.begin(), in_.end());
  in_.clear();
}

}  // namespace sim
