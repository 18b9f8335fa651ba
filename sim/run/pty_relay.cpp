#include "sim/run/pty_relay.h"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace sim {

void PtyRelay::open(Channel& c) {
  char name[128] = {0};
  termios raw{};
  ::cfmakeraw(&raw);
  if (::openpty(&c.master, &c.slave_keep, name, &raw, nullptr) != 0)
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  c.path = name;
  ::fcntl(c.master, F_SETFL, ::fcntl(c.master, F_GETFL) | O_NONBLOCK);
  ::fcntl(c.master, F_SETFD, FD_CLOEXEC);
  ::fcntl(c.slave_keep, F_SETFD, FD_CLOEXEC);
}

void PtyRelay::close(Channel& c) {
  if (c.master >= 0) ::close(c.master);
  if (c.slave_keep >= 0) ::close(c.slave_keep);
  c.master = c.slave_keep = -1;
}

PtyRelay::PtyRelay(bool with_board) {
  open(robot_);
  if (with_board) {
    try {
      open(board_);
    } catch (...) {
      close(robot_);
      throw;
    }
  }
}

PtyRelay::~PtyRelay() {
  close(robot_);
  close(board_);
  if (!link_.empty()) ::unlink(link_.c_str());
}

void PtyRelay::point_link() {
  if (link_.empty()) return;
  struct stat st {};
  if (::lstat(link_.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) throw std::runtime_error(link_ + ": exists and is not a symbolic link");
    ::unlink(link_.c_str());
  }
  if (!robot_.path.empty() && robot_.master >= 0 && ::symlink(robot_.path.c_str(), link_.c_str()) != 0)
    throw std::runtime_error(link_ + ": symlink: " + std::strerror(errno));
}

void PtyRelay::set_link(const std::string& path) {
  link_ = path;
  point_link();
}

void PtyRelay::unplug() {
  if (robot_.master < 0) return;
  close(robot_);
  robot_.dropped += robot_.out.size();
  robot_.out.clear();
  robot_.in.clear();
  if (!link_.empty()) ::unlink(link_.c_str());
}

void PtyRelay::replug() {
  if (robot_.master >= 0) return;
  open(robot_);
  point_link();
}

void PtyRelay::receive(uint8_t byte, double) {
  if (robot_.master >= 0)
    robot_.out.push_back(byte);
  else
    ++robot_.dropped;  // unplugged: the robot's bytes go nowhere
}
void PtyRelay::receive_board(uint8_t byte, double) {
  if (board_.master >= 0) board_.out.push_back(byte);
}

// Writes what the device sent to the client, then reads what the client wrote.
void PtyRelay::pump(Channel& c) {
  if (c.master < 0) return;
  size_t done = 0;
  while (done < c.out.size()) {
    const ssize_t w = ::write(c.master, c.out.data() + done, c.out.size() - done);
    if (w > 0) {
      done += size_t(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    // EAGAIN: the client is not reading and the kernel's buffer is full — the rest is lost, as in a UART.
    c.dropped += c.out.size() - done;
    break;
  }
  c.to_client += done;
  c.out.clear();
  uint8_t buf[512];
  for (;;) {
    const ssize_t n = ::read(c.master, buf, sizeof buf);
    if (n > 0) {
      c.in.insert(c.in.end(), buf, buf + n);
      c.from_client += uint64_t(n);
      continue;
    }
    break;  // EAGAIN: nothing more now (the relay's own slave descriptor keeps EIO away when no client is open)
  }
}

void PtyRelay::advance(double) {
  pump(robot_);
  pump(board_);
}

void PtyRelay::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), robot_.in.begin(), robot_.in.end());
  robot_.in.clear();
}

void PtyRelay::take_board_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), board_.in.begin(), board_.in.end());
  board_.in.clear();
}

}  // namespace sim
