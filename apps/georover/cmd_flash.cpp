// georover flash: programs the built firmware (georover.hex) into an Arduino Uno through its bootloader with
// avrdude (the Debian package), with the settings the Arduino IDE uses for an Uno: part atmega328p,
// programmer "arduino" (the STK500v1 protocol of Optiboot), 115200 bit/s, no chip erase (-D: the
// bootloader erases each page it writes), Intel HEX. --dry-run prints the command line instead.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/georover/commands.h"
#include "apps/georover/options.h"

namespace georover_cli {
namespace {

std::string default_hex() {
#ifdef GEOROVER_DEFAULT_HEX
  return GEOROVER_DEFAULT_HEX;
#else
  return "";
#endif
}

struct FlashArgs {
  std::string port = "/dev/ttyACM0";
  int baud = 115200;
  std::string hex = default_hex();
  std::string avrdude = "avrdude";
  bool dry_run = false;
};

// A word of the command line as a POSIX shell reads it back ('…' where needed).
std::string shell_word(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./:=+,@%") ==
                        std::string::npos)
    return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void register_flash(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<FlashArgs>();
  auto* cmd = app.add_subcommand(
      "flash", "Program the built firmware into an Arduino Uno over its USB serial port with avrdude (the Uno bootloader's settings)");
  cmd->add_option("--port", a->port, "The Uno's serial port (default /dev/ttyACM0)");
  add_integer(*cmd, "--baud", &a->baud, NumericSpec{1200, 2000000, false, false, true, "bit/s"},
              "The bootloader's baud rate (default 115200: the Uno's Optiboot; 57600 for older ATmega328P boards)");
  cmd->add_option("--hex", a->hex,
                  "Intel HEX to program" + (a->hex.empty() ? std::string() : std::string(" (default ") + a->hex + ")"));
  cmd->add_option("--avrdude", a->avrdude, "The avrdude program to run (default: avrdude on the PATH)");
  cmd->add_flag("--dry-run", a->dry_run, "Print the avrdude command line and exit");
  cmd->callback([a, exit_code] {
    const char* who = "georover flash";
    if (a->hex.empty()) {
      std::cerr << who << ": --hex: no firmware was built with this georover; give the .hex to program\n";
      *exit_code = kExitBadInput;
      return;
    }
    struct stat st {};
    if (::stat(a->hex.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
      std::cerr << who << ": --hex: " << a->hex << ": no such file (build it: make firmware)\n";
      *exit_code = kExitBadInput;
      return;
    }
    const std::vector<std::string> argv{a->avrdude, "-p", "atmega328p", "-c", "arduino", "-P", a->port, "-b",
                                        std::to_string(a->baud), "-D", "-U", "flash:w:" + a->hex + ":i"};
    if (a->dry_run) {
      std::string line;
      for (const std::string& w : argv) line += (line.empty() ? "" : " ") + shell_word(w);
      std::cout << line << "\n";
      *exit_code = kExitOk;
      return;
    }
    if (::stat(a->port.c_str(), &st) != 0) {
      std::cerr << who << ": --port: " << a->port << ": " << std::strerror(errno) << " (is the Uno plugged in?)\n";
      *exit_code = kExitBadInput;
      return;
    }
    const pid_t pid = ::fork();
    if (pid < 0) {
      std::cerr << who << ": fork: " << std::strerror(errno) << "\n";
      *exit_code = kExitFailure;
      return;
    }
    if (pid == 0) {
      std::vector<char*> cargv;
      for (const std::string& w : argv) cargv.push_back(const_cast<char*>(w.c_str()));
      cargv.push_back(nullptr);
      ::execvp(cargv[0], cargv.data());
      _exit(errno == ENOENT ? 127 : 126);
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == 127) {
      std::cerr << who << ": " << a->avrdude << ": not found (install it: apt-get install avrdude, or scripts/install-deps)\n";
      *exit_code = kExitFailure;
    } else if (code != 0) {
      std::cerr << who << ": avrdude failed (exit " << code << "): the Uno was not programmed\n";
      *exit_code = kExitFailure;
    } else {
      std::cerr << who << ": " << a->hex << " programmed into the Uno on " << a->port << "\n";
      *exit_code = kExitOk;
    }
  });
}

}  // namespace georover_cli
