// Writes one valid frame of every message type into a directory, as the seed corpus of fuzz_protocol
// (COBS + CRC are hard to discover from nothing). Usage: make_seeds DIR
#include <cstdio>
#include <cstring>
#include <string>

#include "core/protocol.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds DIR\n");
    return 2;
  }
  using core::proto::MsgType;
  const MsgType types[] = {MsgType::kSetWheelSpeeds, MsgType::kSetTwist,   MsgType::kSetMode,
                           MsgType::kHeartbeat,      MsgType::kSetPidGains, MsgType::kScanControl,
                           MsgType::kClearFaults,    MsgType::kTelemetry,  MsgType::kScanBatch,
                           MsgType::kFaultEvent,     MsgType::kAck};
  int seq = 0;
  for (MsgType t : types) {
    core::proto::Message m;
    std::memset(&m, 0, sizeof m);
    m.type = t;
    m.seq = static_cast<uint8_t>(seq++);
    if (t == MsgType::kScanBatch) m.scan_batch.count = 2;
    if (t == MsgType::kSetMode) m.set_mode.mode = 2;
    if (t == MsgType::kScanControl) m.scan_control.run = 1;
    uint8_t wire[core::proto::kMaxWireBytes + 1];
    wire[0] = 0;  // a leading delimiter, as a sender starting a burst would send
    const size_t n = core::proto::encode_frame(m, wire + 1, sizeof wire - 1);
    const std::string path = std::string(argv[1]) + "/seed_" + std::to_string(static_cast<int>(t));
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr || n == 0 || std::fwrite(wire, 1, n + 1, f) != n + 1) {
      std::fprintf(stderr, "make_seeds: cannot write %s\n", path.c_str());
      return 1;
    }
    std::fclose(f);
  }
  return 0;
}
