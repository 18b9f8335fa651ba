#include "firmware/console_command.h"

#include <avr/pgmspace.h>

namespace fw {

TextCommand TextCommandMatcher::feed(uint8_t byte) {
  if (byte == '\r' || byte == '\n') {
    TextCommand c = TextCommand::kNone;
    if (valid_ && len_ == 7 && memcmp_P(line_, PSTR("console"), 7) == 0) c = TextCommand::kConsole;
    if (valid_ && len_ == 6 && memcmp_P(line_, PSTR("binary"), 6) == 0) c = TextCommand::kBinary;
    len_ = 0;
    valid_ = true;
    return c;
  }
  if (byte < 0x20 || byte > 0x7E || len_ >= kMaxLen) {
    valid_ = false;  // not a command line: wait for the next line end
  } else if (valid_) {
    line_[len_++] = static_cast<char>(byte);
  }
  return TextCommand::kNone;
}

}  // namespace fw
