#pragma once
/// \file console_command.h
/// Recognises the two text commands a person can type into the Arduino Serial Monitor (line ending
/// "Newline", "Carriage return" or both): `console` switches to the paper's "angle,range," text output
/// and starts the scan, `binary` switches back to protocol frames. A command counts only as a whole line of
/// printable ASCII between two line ends (or the start), so binary COBS frames, which are not text lines,
/// practically never match (the 9-byte pattern "\n" + word + "\n" inside a frame is needed).
/// The same bytes still go to the controller's frame decoder; Controller::set_console() makes it forget the
/// typed line, so a command costs no malformed-frame count (other typed text is counted when a 0x00 ends it).
#include <stdint.h>

namespace fw {

/// Text commands.
enum class TextCommand : uint8_t { kNone, kConsole, kBinary };

/// Line matcher, fed every received byte. 9 bytes of RAM.
class TextCommandMatcher {
 public:
  /// Feeds one byte; returns the command this byte completed, if any.
  TextCommand feed(uint8_t byte);

 private:
  static constexpr uint8_t kMaxLen = 7;  // "console"
  char line_[kMaxLen];
  uint8_t len_ = 0;     // characters of the current line
  bool valid_ = true;   // the current line started at a line end and is printable so far
};

}  // namespace fw
