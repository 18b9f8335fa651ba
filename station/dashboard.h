#pragma once
/// \file dashboard.h
/// station::Dashboard — the ground station's live page (`georover mission|navigate … --serve [ADDR:]PORT`): an
/// HTTP server (Debian's cpp-httplib) on its own threads that serves one self-contained page (its script and
/// Debian's dygraphs and Leaflet embedded: no CDN), the run's latest state and map as JSON, a Server-Sent
/// Events stream of them, and the operator's commands. The run publishes; the server never touches the run:
/// commands are queued, validated as the protocol decoder validates frames, and taken by the run at its next
/// step.
///
/// Routes: GET / (the page), GET /api/state, GET /api/map (JSON), GET /events (SSE: "state" events at the
/// rate the run publishes, ≥ 5 Hz, and "map" events when the map changes), POST /api/command (JSON body,
/// parse_command). Security: bound to 127.0.0.1 by default; bound to any other address, every POST must
/// carry the token printed at start in the header X-Georover-Token (403 otherwise). Bodies over 4 KiB are
/// refused (413), and bad commands get 400 with one line saying why; nothing a request sends can stop the
/// server.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace station {

/// An operator's command from the page.
struct OperatorCommand {
  enum class Kind : uint8_t { kEStop, kResume, kManual, kTwist, kSeek, kPlay, kPause };
  Kind kind = Kind::kEStop;
  double speed_mps = 0, yaw_rate_radps = 0;  ///< kTwist
  double t_s = 0;                            ///< kSeek: the replay's time (s)
};
const char* to_string(OperatorCommand::Kind k);

/// Parses a command body: a JSON object {"command": "estop" | "resume" | "manual" | "twist"} and, for twist,
/// "speed_mps" in [-2, 2] and "yaw_rate_radps" in [-5, 5] (finite numbers) — or, for a replay, {"command":
/// "seek" | "play" | "pause"} and, for seek, "t_s" in [0, 1e7]. Any other key, type or value, or a command of
/// the other kind of run, is refused: nullopt, and *why names the field and what it must be.
std::optional<OperatorCommand> parse_command(const std::string& body, std::string* why, bool replay = false);

/// "[ADDR:]PORT" → address and port (address "127.0.0.1" when absent; port 0 = any free one). nullopt and
/// *why when malformed or out of range.
struct ServeAddress {
  std::string address = "127.0.0.1";
  int port = 0;
};
std::optional<ServeAddress> parse_serve_address(const std::string& text, std::string* why);

class Dashboard {
 public:
  /// Binds and starts serving. A token is generated (from /dev/urandom) when the address is not a loopback
  /// one. Throws std::runtime_error when the address cannot be bound.
  /// replay: the page drives a replay (seek, play, pause) instead of a robot.
  Dashboard(const ServeAddress& where, const std::string& title, bool replay = false);
  ~Dashboard();
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  int port() const { return port_; }
  const std::string& address() const { return where_.address; }
  /// Empty on a loopback bind.
  const std::string& token() const { return token_; }
  /// The page's address (with #token=… when one is needed).
  std::string url() const;

  /// The latest state (a JSON object as text); SSE clients get it as a "state" event.
  void publish_state(std::string json);
  /// The latest map (a JSON object as text); SSE clients get it as a "map" event.
  void publish_map(std::string json);
  /// The commands that arrived since the last call, oldest first.
  std::vector<OperatorCommand> take_commands();

  struct Counters {
    uint64_t requests = 0, commands = 0, rejected = 0, unauthorised = 0, sse_clients = 0;
  };
  Counters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ServeAddress where_;
  int port_ = 0;
  std::string token_;
};

}  // namespace station
