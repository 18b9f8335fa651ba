#include "hil/flashed_params.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstddef>

#include "core/controller.h"
#include "sim/run/runner.h"

namespace hil {

namespace {

// The bytes read from flash: the leading fields, up to and including encoder_counts_per_rev.
constexpr size_t kLeadingBytes = offsetof(core::ControllerParams, encoder_counts_per_rev) + sizeof(uint16_t);

float float_at(const uint8_t* b, size_t offset) {
  float f;
  std::memcpy(&f, b + offset, sizeof f);  // both little-endian IEEE single
  return f;
}

bool same(float a, float b) { return std::fabs(a - b) <= 1e-6f * std::fmax(std::fabs(a), std::fabs(b)); }

}  // namespace

FlashedRobotParams read_flashed_params(const Avr& avr) {
  const std::string suffix = "::kParams";
  for (const auto& [address, name] : avr.code_symbols()) {
    if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    uint8_t b[kLeadingBytes];
    if (!avr.read_flash(address, b, sizeof b)) break;
    FlashedRobotParams p;
    p.wheel_radius_m = float_at(b, offsetof(core::ControllerParams, geometry) + offsetof(core::DriveGeometry, wheel_radius_m));
    p.track_m = float_at(b, offsetof(core::ControllerParams, geometry) + offsetof(core::DriveGeometry, track_m));
    p.scan_angle_step_rad = float_at(b, offsetof(core::ControllerParams, scan) + offsetof(core::ScanConfig, angle_step_rad));
    std::memcpy(&p.encoder_counts_per_rev, b + offsetof(core::ControllerParams, encoder_counts_per_rev), sizeof(uint16_t));
    return p;
  }
  throw FirmwareError("firmware: no flashed controller parameters (symbol kParams) in the .elf: cannot check them "
                      "against the scenario's robot");
}

std::vector<std::string> flashed_param_mismatches(const sim::Scenario& sc, const FlashedRobotParams& f,
                                                  const std::string& firmware) {
  std::vector<std::string> out;
  if (!sim::controller_param_errors(sc).empty()) return out;
  const core::ControllerParams want = sim::controller_params_for(sc);
  char buf[320];
  if (!same(want.geometry.wheel_radius_m, f.wheel_radius_m)) {
    std::snprintf(buf, sizeof buf, "robot.wheel_radius_m = %.6g m, but %s has geometry.wheel_radius_m = %.6g m",
                  double(sc.vehicle.robot.wheel_radius_m), firmware.c_str(), double(f.wheel_radius_m));
    out.emplace_back(buf);
  }
  if (!same(want.geometry.track_m, f.track_m)) {
    std::snprintf(buf, sizeof buf, "robot.track_m = %.6g m, but %s has geometry.track_m = %.6g m",
                  double(sc.vehicle.robot.track_m), firmware.c_str(), double(f.track_m));
    out.emplace_back(buf);
  }
  if (want.encoder_counts_per_rev != f.encoder_counts_per_rev) {
    std::snprintf(buf, sizeof buf,
                  "sensors.encoder.counts_per_rev = %lld quadrature edges per wheel turn (%u counts after the x2 "
                  "decoding), but %s has encoder_counts_per_rev = %u (%u edges)",
                  static_cast<long long>(sc.sensors.encoder.counts_per_rev), unsigned(want.encoder_counts_per_rev),
                  firmware.c_str(), unsigned(f.encoder_counts_per_rev), 2u * f.encoder_counts_per_rev);
    out.emplace_back(buf);
  }
  if (sc.sensors.scanner_enabled && !same(want.scan.angle_step_rad, f.scan_angle_step_rad)) {
    const sim::StepperParams& st = sc.sensors.scanner.stepper;
    std::snprintf(buf, sizeof buf,
                  "the scanner makes %d steps per revolution (%.6g rad each), but %s has scan.angle_step_rad = %.6g "
                  "rad (%.6g steps)",
                  st.full_steps_per_rev * st.microsteps, double(want.scan.angle_step_rad), firmware.c_str(),
                  double(f.scan_angle_step_rad), 2.0 * M_PI / double(f.scan_angle_step_rad));
    out.emplace_back(buf);
  }
  return out;
}

}  // namespace hil
