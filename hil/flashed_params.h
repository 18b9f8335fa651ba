#pragma once
/// \file flashed_params.h
/// The robot's parameters as a firmware .elf has them flashed, and how they compare with a scenario's robot:
/// under HIL the parameters live in the .elf (fw::kParams, a core::ControllerParams in flash), so a
/// scenario describing another robot is an error, not a silent mismatch.
#include <cstdint>
#include <string>
#include <vector>

#include "hil/avr.h"
#include "sim/scenario/scenario.h"

namespace hil {

/// The leading (robot-description) fields of the flashed core::ControllerParams, whose layout is the same
/// on the host and the AVR (core/controller.h asserts it).
struct FlashedRobotParams {
  float wheel_radius_m = 0;          ///< geometry.wheel_radius_m (m)
  float track_m = 0;                 ///< geometry.track_m (m)
  float scan_angle_step_rad = 0;     ///< scan.angle_step_rad (rad)
  uint16_t encoder_counts_per_rev = 0;  ///< encoder_counts_per_rev (-)
};

/// Reads them from the chip's flash image (the symbol "…kParams"). Throws FirmwareError, one line, when the
/// .elf has no such symbol (no symbol table, or a firmware that is not georover's).
FlashedRobotParams read_flashed_params(const Avr& avr);

/// Where the scenario's robot (sim::controller_params_for) and the flashed parameters differ, one line
/// each naming the scenario key and both values, e.g. "robot.track_m = 0.3 m, but the firmware has
/// track_m = 0.24 m"; empty when they agree (to float precision) and when the scenario cannot be given
/// to a controller at all (sim::controller_param_errors says why).
std::vector<std::string> flashed_param_mismatches(const sim::Scenario& scenario, const FlashedRobotParams& flashed,
                                                  const std::string& firmware = "the firmware");

}  // namespace hil
