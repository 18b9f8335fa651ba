#include "station/dashboard.h"

#include <httplib.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "station/dashboard_page.h"
#include "telemetry/web_assets.h"

namespace station {

const char* to_string(OperatorCommand::Kind k) {
  switch (k) {
    case OperatorCommand::Kind::kEStop: return "estop";
    case OperatorCommand::Kind::kResume: return "resume";
    case OperatorCommand::Kind::kManual: return "manual";
    case OperatorCommand::Kind::kTwist: return "twist";
    case OperatorCommand::Kind::kSeek: return "seek";
    case OperatorCommand::Kind::kPlay: return "play";
    case OperatorCommand::Kind::kPause: return "pause";
  }
  return "?";
}

std::optional<OperatorCommand> parse_command(const std::string& body, std::string* why, bool replay) {
  const auto fail = [&](const std::string& w) -> std::optional<OperatorCommand> {
    if (why) *why = w;
    return std::nullopt;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body);
  } catch (const nlohmann::json::exception&) {
    return fail("the body is not JSON");
  }
  if (!j.is_object()) return fail("the body must be a JSON object");
  const char* const kinds = replay ? "seek, play, pause (this is a replay)" : "estop, resume, manual, twist";
  if (!j.contains("command") || !j["command"].is_string()) return fail(std::string("command: must be one of ") + kinds);
  const std::string c = j["command"].get<std::string>();
  OperatorCommand out;
  const auto range = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  const auto number = [&](const char* key, double lo, double hi, double* v) -> bool {
    if (!j.contains(key) || !j[key].is_number()) {
      if (why) *why = std::string(key) + ": must be a number in [" + range(lo) + ", " + range(hi) + "]";
      return false;
    }
    *v = j[key].get<double>();
    if (!std::isfinite(*v) || *v < lo || *v > hi) {
      if (why) *why = std::string(key) + ": must be a number in [" + range(lo) + ", " + range(hi) + "]";
      return false;
    }
    return true;
  };
  size_t expected_keys = 1;
  const bool replay_command = c == "seek" || c == "play" || c == "pause";
  if (replay_command != replay && (replay_command || c == "estop" || c == "resume" || c == "manual" || c == "twist"))
    return fail("command: must be one of " + std::string(kinds) + " (got '" + c + "')");
  if (c == "seek") {
    out.kind = OperatorCommand::Kind::kSeek;
    if (!number("t_s", 0, 1e7, &out.t_s)) return std::nullopt;
    expected_keys = 2;
  } else if (c == "play") {
    out.kind = OperatorCommand::Kind::kPlay;
  } else if (c == "pause") {
    out.kind = OperatorCommand::Kind::kPause;
  } else if (c == "estop") {
    out.kind = OperatorCommand::Kind::kEStop;
  } else if (c == "resume") {
    out.kind = OperatorCommand::Kind::kResume;
  } else if (c == "manual") {
    out.kind = OperatorCommand::Kind::kManual;
  } else if (c == "twist") {
    out.kind = OperatorCommand::Kind::kTwist;
    if (!number("speed_mps", -2, 2, &out.speed_mps) || !number("yaw_rate_radps", -5, 5, &out.yaw_rate_radps)) return std::nullopt;
    expected_keys = 3;
  } else {
    return fail("command: must be one of " + std::string(kinds) + " (got '" + c.substr(0, 32) + "')");
  }
  if (j.size() != expected_keys) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "command" && it.key() != "speed_mps" && it.key() != "yaw_rate_radps" && it.key() != "t_s")
        return fail("unknown key '" + it.key().substr(0, 32) + "'");
    return fail(c + ": takes " + (expected_keys == 1 ? "no other key" : c == "seek" ? "t_s only" : "speed_mps and yaw_rate_radps only"));
  }
  return out;
}

std::optional<ServeAddress> parse_serve_address(const std::string& text, std::string* why) {
  ServeAddress a;
  std::string port = text;
  const size_t colon = text.rfind(':');
  if (colon != std::string::npos) {
    a.address = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (a.address.size() > 2 && a.address.front() == '[' && a.address.back() == ']') a.address = a.address.substr(1, a.address.size() - 2);
    if (a.address.empty()) {
      if (why) *why = "must be [ADDR:]PORT, e.g. 8080 or 0.0.0.0:8080 (got '" + text + "')";
      return std::nullopt;
    }
  }
  char* end = nullptr;
  errno = 0;
  const long p = port.empty() ? -1 : std::strtol(port.c_str(), &end, 10);
  if (port.empty() || errno != 0 || *end != 0 || p < 0 || p > 65535) {
    if (why) *why = "port: must be an integer in [0, 65535] (0: any free port) (got '" + port + "')";
    return std::nullopt;
  }
  a.port = int(p);
  return a;
}

namespace {

bool loopback(const std::string& a) { return a == "localhost" || a == "::1" || a.rfind("127.", 0) == 0; }

std::string random_token() {
  std::ifstream u("/dev/urandom", std::ios::binary);
  unsigned char b[16] = {0};
  if (!u.read(reinterpret_cast<char*>(b), sizeof b)) throw std::runtime_error("/dev/urandom: cannot read a token");
  std::string t;
  char h[3];
  for (unsigned char c : b) {
    std::snprintf(h, sizeof h, "%02x", c);
    t += h;
  }
  return t;
}

void json_error(httplib::Response& res, int status, const std::string& why) {
  res.status = status;
  res.set_content(nlohmann::json({{"error", why}}).dump(), "application/json");
}

}  // namespace

struct Dashboard::Impl {
  httplib::Server svr;
  std::thread thread;
  mutable std::mutex m;
  std::condition_variable cv;
  std::string state = "{}", map = "{}", page;
  uint64_t state_version = 0, map_version = 0;
  std::vector<OperatorCommand> commands;
  Counters counters;
  bool stopping = false;
  int live_streams = 0;  // open /events streams: each holds a server thread
};

namespace {
// The server's threads, and how many of them live views may hold: the rest always answer the page and, above
// all, the operator's commands (an E-STOP must never wait for a thread).
constexpr size_t kServerThreads = 16;
constexpr int kMaxStreams = 8;
}  // namespace

Dashboard::Dashboard(const ServeAddress& where, const std::string& title, bool replay)
    : impl_(std::make_unique<Impl>()), where_(where) {
  if (!loopback(where_.address)) token_ = random_token();
  Impl* im = impl_.get();
  using telemetry::web_assets::join;
  im->page = dashboard_page(title, join(telemetry::web_assets::kDygraphJs), join(telemetry::web_assets::kDygraphCss),
                            join(telemetry::web_assets::kLeafletJs), join(telemetry::web_assets::kLeafletCss), !token_.empty());
  httplib::Server& s = im->svr;
  s.set_payload_max_length(4096);
  s.set_read_timeout(5, 0);
  s.set_write_timeout(5, 0);
  s.set_keep_alive_max_count(1000);
  s.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
  s.set_pre_routing_handler([im](const httplib::Request&, httplib::Response&) {
    std::lock_guard<std::mutex> lk(im->m);
    ++im->counters.requests;
    return httplib::Server::HandlerResponse::Unhandled;
  });
  s.Get("/", [im](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(im->page, "text/html; charset=utf-8");
  });
  s.Get("/api/state", [im](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lk(im->m);
    res.set_header("Cache-Control", "no-store");
    res.set_content(im->state, "application/json");
  });
  s.Get("/api/map", [im](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lk(im->m);
    res.set_header("Cache-Control", "no-store");
    res.set_content(im->map, "application/json");
  });
  s.Get("/events", [im](const httplib::Request&, httplib::Response& res) {
    {
      std::lock_guard<std::mutex> lk(im->m);
      if (im->live_streams >= kMaxStreams) {
        json_error(res, 503, "too many live views of this run (" + std::to_string(kMaxStreams) + "): close one");
        return;
      }
      ++im->live_streams;
      ++im->counters.sse_clients;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider("text/event-stream", [im, sent_state = uint64_t(0), sent_map = uint64_t(0)](
                                                              size_t, httplib::DataSink& sink) mutable {
      std::unique_lock<std::mutex> lk(im->m);
      im->cv.wait_for(lk, std::chrono::seconds(1),
                      [&] { return im->stopping || im->state_version != sent_state || im->map_version != sent_map; });
      if (im->stopping) return false;
      std::string out;
      if (im->map_version != sent_map) {
        sent_map = im->map_version;
        out += "event: map\ndata: " + im->map + "\n\n";
      }
      if (im->state_version != sent_state) {
        sent_state = im->state_version;
        out += "event: state\ndata: " + im->state + "\n\n";
      }
      lk.unlock();
      if (out.empty()) out = ": keep-alive\n\n";
      return sink.write(out.data(), out.size());
    }, [im](bool) {
      std::lock_guard<std::mutex> lk(im->m);
      --im->live_streams;
    });
  });
  const std::string token = token_;
  s.Post("/api/command", [im, token, replay](const httplib::Request& req, httplib::Response& res) {
    if (!token.empty() && req.get_header_value("X-Georover-Token") != token) {
      {
        std::lock_guard<std::mutex> lk(im->m);
        ++im->counters.unauthorised;
      }
      json_error(res, 403, "this dashboard is not on a loopback address: a command needs the token printed at start "
                           "(header X-Georover-Token)");
      return;
    }
    std::string why;
    const std::optional<OperatorCommand> c = parse_command(req.body, &why, replay);
    std::lock_guard<std::mutex> lk(im->m);
    if (!c) {
      ++im->counters.rejected;
      json_error(res, 400, why);
      return;
    }
    ++im->counters.commands;
    im->commands.push_back(*c);
    res.status = 202;
    res.set_content(nlohmann::json({{"accepted", to_string(c->kind)}}).dump(), "application/json");
  });
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) res.set_content(nlohmann::json({{"error", res.status == 404 ? "no such page" : "bad request"}}).dump(), "application/json");
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    json_error(res, 500, "internal error");
  });
  if (where_.port == 0) {
    port_ = s.bind_to_any_port(where_.address);
    if (port_ <= 0) throw std::runtime_error("--serve: cannot bind " + where_.address + " (" + std::strerror(errno) + ")");
  } else {
    if (!s.bind_to_port(where_.address, where_.port))
      throw std::runtime_error("--serve: cannot bind " + where_.address + ":" + std::to_string(where_.port) + " (" +
                               std::strerror(errno) + ")");
    port_ = where_.port;
  }
  im->thread = std::thread([im] { im->svr.listen_after_bind(); });
}

Dashboard::~Dashboard() {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
  impl_->svr.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string Dashboard::url() const {
  const bool v6 = where_.address.find(':') != std::string::npos;
  std::string host = where_.address == "0.0.0.0" ? "127.0.0.1" : v6 ? "[" + where_.address + "]" : where_.address;
  std::string u = "http://" + host + ":" + std::to_string(port_) + "/";
  if (!token_.empty()) u += "#token=" + token_;
  return u;
}

void Dashboard::publish_state(std::string json) {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->state = std::move(json);
    ++impl_->state_version;
  }
  impl_->cv.notify_all();
}

void Dashboard::publish_map(std::string json) {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->map = std::move(json);
    ++impl_->map_version;
  }
  impl_->cv.notify_all();
}

std::vector<OperatorCommand> Dashboard::take_commands() {
  std::lock_guard<std::mutex> lk(impl_->m);
  std::vector<OperatorCommand> out;
  out.swap(impl_->commands);
  return out;
}

Dashboard::Counters Dashboard::counters() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->counters;
}

}  // namespace station
