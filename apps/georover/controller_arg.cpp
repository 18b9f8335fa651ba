#include "apps/georover/controller_arg.h"

#include <iostream>
#include <vector>

#include "apps/georover/commands.h"
#ifdef GEOROVER_HAVE_HIL
#include "hil/flashed_params.h"
#include "hil/hil_controller.h"
#endif

namespace georover_cli {

std::string default_firmware() {
#ifdef GEOROVER_DEFAULT_FIRMWARE
  return GEOROVER_DEFAULT_FIRMWARE;
#else
  return "";
#endif
}

std::unique_ptr<sim::RobotController> make_controller(const sim::Scenario& sc, const std::string& controller,
                                                      const std::string& firmware, const char* who, int* exit_code) {
  std::vector<std::string> errors = sim::controller_param_errors(sc);
  std::unique_ptr<sim::RobotController> ctl;
  auto fail = [&](const std::string& m) {
    std::cerr << who << ": " << m << "\n";
    *exit_code = kExitBadInput;
    return nullptr;
  };
  if (controller == "hil") {
#ifdef GEOROVER_HAVE_HIL
    hil::HilParams hp;
    hp.firmware = firmware.empty() ? default_firmware() : firmware;
    if (hp.firmware.empty()) return fail("no firmware given (--firmware PATH) and this build has no firmware target");
    try {
      hil::Avr probe(hp.firmware);
      if (errors.empty()) errors = hil::flashed_param_mismatches(sc, hil::read_flashed_params(probe), "the firmware " + hp.firmware);
      if (errors.empty()) ctl = std::make_unique<hil::HilController>(hp, sc);
    } catch (const hil::FirmwareError& e) {
      return fail(e.what());
    }
#else
    return fail("--controller hil: this build has no HIL support");
#endif
  } else if (!firmware.empty()) {
    return fail("--firmware: only with --controller hil");
  }
  if (!errors.empty()) {
    for (const std::string& e : errors) std::cerr << who << ": " << e << "\n";
    *exit_code = kExitBadInput;
    return nullptr;
  }
  if (!ctl) ctl = std::make_unique<sim::CoreLoopController>(sim::core_loop_params(sc));
  return ctl;
}

}  // namespace georover_cli
