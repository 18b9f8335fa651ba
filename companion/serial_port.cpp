#include "companion/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace companion {
namespace {

bool baud_constant(uint32_t baud, speed_t& out) {
  switch (baud) {
    case 9600: out = B9600; return true;
    case 19200: out = B19200; return true;
    case 38400: out = B38400; return true;
    case 57600: out = B57600; return true;
    case 115200: out = B115200; return true;
    case 230400: out = B230400; return true;
    case 460800: out = B460800; return true;
    case 500000: out = B500000; return true;
    case 921600: out = B921600; return true;
    case 1000000: out = B1000000; return true;
    case 2000000: out = B2000000; return true;
    default: return false;
  }
}

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

bool is_supported_baud(uint32_t baud) {
  speed_t s = B0;
  return baud_constant(baud, s);
}

SerialPort::SerialPort(std::string path, uint32_t baud) : path_(std::move(path)), baud_(baud) {
  speed_t s = B0;
  if (!baud_constant(baud_, s))
    throw std::invalid_argument("baud: " + std::to_string(baud_) +
                                " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, "
                                "1000000, 2000000");
  if (!open_now()) throw std::runtime_error(path_ + ": " + error_);
}

SerialPort::~SerialPort() { close(); }

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SerialPort::lost(const std::string& why) {
  error_ = why;
  close();
}

bool SerialPort::open_now() {
  close();
  const int fd = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error_ = errno_text("open");
    return false;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    error_ = errno_text("not a serial device (tcgetattr)");
    ::close(fd);
    return false;
  }
  ::cfmakeraw(&tio);                     // no echo, no line editing, no CR/LF translation, 8 data bits
  tio.c_cflag &= ~(PARENB | CSTOPB | CRTSCTS);  // no parity, 1 stop bit, no hardware flow control
  tio.c_cflag |= CLOCAL | CREAD | HUPCL;  // ignore modem lines for reading; drop DTR on close
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  speed_t s = B115200;
  baud_constant(baud_, s);
  if (::cfsetispeed(&tio, s) != 0 || ::cfsetospeed(&tio, s) != 0 || ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    error_ = errno_text("cannot configure the port (tcsetattr)");
    ::close(fd);
    return false;
  }
  ::tcflush(fd, TCIOFLUSH);  // bytes from before the open (a previous session) are not this link's
  fd_ = fd;
  error_.clear();
  return true;
}

bool SerialPort::reopen() { return open_now(); }

bool SerialPort::read_some(std::vector<uint8_t>& out, int timeout_ms) {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms < 0 ? 0 : timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return true;
    lost(errno_text("poll"));
    return false;
  }
  if (r == 0) return true;
  if (p.revents & POLLNVAL) {
    lost("the port was closed");
    return false;
  }
  uint8_t buf[512];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0) {
      out.insert(out.end(), buf, buf + n);
      if (size_t(n) < sizeof buf) return true;
      continue;
    }
    if (n == 0) {
      // A tty read returns 0 with VMIN = 0 when nothing is there; after POLLHUP it is the far end gone.
      if (p.revents & (POLLHUP | POLLERR)) {
        lost("the far end hung up");
        return false;
      }
      return true;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
    lost(errno_text("read"));  // EIO: a pseudo-terminal's far end closed, or a USB device unplugged
    return false;
  }
}

bool SerialPort::write_all(const uint8_t* data, size_t n, int timeout_ms) {
  if (fd_ < 0) return false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms < 0 ? 0 : timeout_ms);
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd_, data + done, n - done);
    if (w > 0) {
      done += size_t(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      lost(errno_text("write"));
      return false;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      lost("write: the device took " + std::to_string(done) + " of " + std::to_string(n) + " bytes in " +
           std::to_string(timeout_ms) + " ms");
      return false;
    }
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, int(left.count())) < 0 && errno != EINTR) {
      lost(errno_text("poll"));
      return false;
    }
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
      lost("the far end hung up");
      return false;
    }
  }
  return true;
}

}  // namespace companion
