#include "companion/port_runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/protocol.h"

namespace companion {
namespace {

void check(bool ok, const char* field, const char* range, double v) {
  if (!ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: must be %s (got %g)", field, range, v);
    throw std::invalid_argument(buf);
  }
}

std::string fmt_s(const char* f, double v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

void validate(const PortRunParams& p) {
  check(std::isfinite(p.first_telemetry_timeout_s) && p.first_telemetry_timeout_s > 0, "first_telemetry_timeout_s", "> 0 s",
        p.first_telemetry_timeout_s);
  check(std::isfinite(p.reconnect_period_s) && p.reconnect_period_s > 0, "reconnect_period_s", "> 0 s", p.reconnect_period_s);
  check(std::isfinite(p.reconnect_timeout_s) && p.reconnect_timeout_s >= 0, "reconnect_timeout_s", ">= 0 s",
        p.reconnect_timeout_s);
  check(std::isfinite(p.tick_s) && p.tick_s > 0 && p.tick_s <= 1, "tick_s", "in (0, 1] s", p.tick_s);
  check(std::isfinite(p.write_timeout_s) && p.write_timeout_s > 0, "write_timeout_s", "> 0 s", p.write_timeout_s);
  check(std::isfinite(p.max_duration_s) && p.max_duration_s > 0, "max_duration_s", "> 0 s", p.max_duration_s);
}

const char* to_string(PortRunEnd e) {
  switch (e) {
    case PortRunEnd::kStopped: return "stopped";
    case PortRunEnd::kNoTelemetry: return "no_telemetry";
    case PortRunEnd::kLinkLost: return "link_lost";
    case PortRunEnd::kDurationLimit: return "duration_limit";
  }
  return "?";
}

PortRunResult run_over_port(Companion& companion, SerialPort& port, const PortRunParams& params,
                            const std::function<bool(double t_s)>& stop_requested,
                            const std::function<void(double t_s, const char* kind, const std::string& detail)>& on_event) {
  return run_over_port(companion, port, nullptr, params, stop_requested, on_event);
}

PortRunResult run_over_port(Companion& companion, SerialPort& port, SerialPort* board_port, const PortRunParams& params,
                            const std::function<bool(double t_s)>& stop_requested,
                            const std::function<void(double t_s, const char* kind, const std::string& detail)>& on_event) {
  validate(params);
  using clock = std::chrono::steady_clock;
  const clock::time_point t0 = clock::now();
  const auto now_s = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
  const auto log = [&](double t, const char* kind, const std::string& detail) {
    if (on_event) on_event(t, kind, detail);
  };
  PortRunResult res;
  core::proto::HostDecoder decoder;
  core::proto::Message msg;
  BoardLink board_monitor;  // the runner's own decoder of the board's frames: when it has spoken, and counters
  std::vector<uint8_t> rx, tx;
  const int tick_ms = std::max(1, int(std::lround(params.tick_s * 1e3)));
  const int write_ms = std::max(1, int(std::lround(params.write_timeout_s * 1e3)));

  bool heard = false;          // a Telemetry since the port (re)opened
  double opened_s = 0;         // when the port last opened
  double lost_s = -1;          // when it was lost (−1: it is open)
  double last_try_s = 0;
  if (port.is_open()) log(0, "link_open", port.path() + fmt_s(" at %.0f bit/s: waiting for the robot's first Telemetry", port.baud()));

  // The board's line: the same life, but it never ends the run.
  bool board_heard = false, board_silent_logged = false;
  double board_opened_s = 0, board_lost_s = -1, board_last_try_s = 0;
  uint64_t board_telemetry_seen = 0;
  if (board_port) {
    if (board_port->is_open())
      log(0, "board_open", board_port->path() + fmt_s(" at %.0f bit/s: waiting for the sensor board's first Telemetry", board_port->baud()));
    else
      board_lost_s = 0;
  }
  const auto board_lost = [&](double t) {
    ++res.board_link_losses;
    board_lost_s = board_last_try_s = t;
    board_heard = false;
    log(t, "board_lost", board_port->last_error());
  };

  const auto finish = [&](PortRunEnd e, const std::string& m) {
    res.end = e;
    res.message = m;
    res.wall_s = now_s();
    res.board = board_monitor.health();
    return res;
  };

  for (;;) {
    double t = now_s();
    if (t >= params.max_duration_s) return finish(PortRunEnd::kDurationLimit, fmt_s("wall-clock limit of %.0f s reached", params.max_duration_s));
    if (port.is_open()) {
      rx.clear();
      const bool ok = port.read_some(rx, tick_ms);
      t = now_s();
      for (uint8_t b : rx) {
        companion.receive(b, t);
        if (decoder.feed(b, msg) == core::proto::DecodeStatus::kMessage && msg.type == core::proto::MsgType::kTelemetry) {
          ++res.telemetry_frames;
          if (!heard) {
            heard = true;
            log(t, "telemetry", fmt_s("first Telemetry %.2f s after the port opened", t - opened_s));
          }
        }
      }
      res.bytes_rx += rx.size();
      if (!ok) {
        ++res.link_losses;
        lost_s = last_try_s = t;
        heard = false;
        decoder.reset_frame();
        log(t, "link_lost", port.last_error());
      } else if (!heard && t - opened_s > params.first_telemetry_timeout_s) {
        return finish(PortRunEnd::kNoTelemetry,
                      port.path() + fmt_s(": no Telemetry from the robot within %.1f s of opening the port "
                                          "(is the georover firmware flashed, and the baud rate the same?)",
                                          params.first_telemetry_timeout_s));
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(tick_ms));
      t = now_s();
      if (lost_s < 0) lost_s = t;
      if (t - last_try_s >= params.reconnect_period_s) {
        last_try_s = t;
        if (port.reopen()) {
          ++res.reconnects;
          opened_s = t;
          log(t, "link_back", fmt_s("port open again after %.1f s: waiting for a Telemetry", t - lost_s));
          lost_s = -1;
        }
      }
      if (!port.is_open() && t - lost_s >= params.reconnect_timeout_s)
        return finish(PortRunEnd::kLinkLost, port.path() + fmt_s(": the robot has been gone for %.0f s (", t - lost_s) +
                                                 port.last_error() + ")");
    }
    if (board_port) {
      if (board_port->is_open()) {
        rx.clear();
        const bool ok = board_port->read_some(rx, 0);
        t = now_s();
        for (uint8_t b : rx) {
          companion.receive_board(b, t);
          board_monitor.receive(b, t);
        }
        res.board_bytes_rx += rx.size();
        if (board_monitor.health().telemetry > board_telemetry_seen) {
          board_telemetry_seen = board_monitor.health().telemetry;
          if (!board_heard) {
            board_heard = true;
            board_silent_logged = false;
            log(t, "board_telemetry", fmt_s("first sensor board Telemetry %.2f s after its port opened", t - board_opened_s));
          }
        }
        if (!ok) {
          board_lost(t);
        } else if (!board_heard && !board_silent_logged && t - board_opened_s > params.first_telemetry_timeout_s) {
          board_silent_logged = true;
          log(t, "board_silent", board_port->path() + fmt_s(": no Telemetry from the sensor board within %.1f s of opening its port",
                                                            params.first_telemetry_timeout_s));
        }
      } else if (t - board_last_try_s >= params.reconnect_period_s) {
        board_last_try_s = t;
        if (board_lost_s < 0) board_lost_s = t;
        if (board_port->reopen()) {
          ++res.board_reconnects;
          board_opened_s = t;
          log(t, "board_back", fmt_s("sensor board port open again after %.1f s", t - board_lost_s));
          board_lost_s = -1;
        }
      }
    }
    companion.advance(t);
    tx.clear();
    companion.take_tx(tx);
    // Nothing goes out before the robot has spoken: an Uno in its bootloader takes bytes as a sketch upload.
    if (heard && !tx.empty() && port.is_open()) {
      if (port.write_all(tx.data(), tx.size(), write_ms)) {
        res.bytes_tx += tx.size();
      } else {
        ++res.link_losses;
        lost_s = last_try_s = t;
        heard = false;
        decoder.reset_frame();
        log(t, "link_lost", port.last_error());
      }
    }
    tx.clear();
    companion.take_board_tx(tx);
    if (board_port && board_heard && !tx.empty() && board_port->is_open()) {
      if (board_port->write_all(tx.data(), tx.size(), write_ms))
        res.board_bytes_tx += tx.size();
      else
        board_lost(t);
    }
    if (stop_requested && stop_requested(t)) return finish(PortRunEnd::kStopped, "");
  }
}

}  // namespace companion
