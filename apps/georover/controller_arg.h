#pragma once
/// \file controller_arg.h
/// The robot controller a companion subcommand drives (--controller core|hil, --firmware): built once here
/// for navigate, odometry and mission, with the same checks — the scenario's parameters against the
/// controller's, and for HIL against the parameters flashed in the .elf.
#include <memory>
#include <string>

#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {

/// The firmware .elf this build made (empty without a firmware target).
std::string default_firmware();

/// core: sim::CoreLoopController; hil: the firmware (firmware, or default_firmware() when empty) in simavr.
/// On bad input prints "who: message" lines to stderr, sets *exit_code to kExitBadInput and returns null.
std::unique_ptr<sim::RobotController> make_controller(const sim::Scenario& sc, const std::string& controller,
                                                      const std::string& firmware, const char* who, int* exit_code);

}  // namespace georover_cli
