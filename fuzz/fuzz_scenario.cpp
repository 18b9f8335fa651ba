// libFuzzer target for the scenario loader: arbitrary text → TOML parse → key registry → every
// range, combination and model check (sim::load_scenario_text). Rejecting the text with a
// sim::ScenarioError "fuzz.toml:LINE: …" is the expected outcome for bad input; any other exception
// (e.g. the registry's std::logic_error for a key the loader asks for but does not declare), a crash, a
// leak or a sanitizer report is a bug. The load may not read files (a heightmap path is rejected before
// it is opened) and its terrain grid is capped at 10^5 nodes, so no input is slow or allocates much.
// Seeds: scenarios/*.toml. Build and run: scripts/run-fuzz [SECONDS]
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmath>
#include <string>

#include "sim/scenario/scenario.h"

namespace {

void check(bool ok) {
  if (!ok) abort();  // libFuzzer records the input that got here
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::LoadLimits limits;
  limits.read_files = false;
  limits.max_grid_nodes = 1e5;
  try {
    const sim::Scenario s = sim::load_scenario_text(text, "fuzz.toml", "", limits);
    // A scenario that loads is complete and can be queried where the robot starts.
    check(s.ground && s.obstacles && s.fields);
    check(s.duration_s > 0 && s.step_s > 0 && s.log_rate_hz * s.step_s <= 1.0 + 1e-9);
    const sim::GroundContact g = s.ground->at(s.start_x_m, s.start_y_m);
    check(std::isfinite(g.height_m));
    check(!s.obstacles->penetration(sim::Circle{sim::Vec2(s.start_x_m, s.start_y_m), 0.0}).colliding);
  } catch (const sim::ScenarioError& e) {
    check(std::string(e.what()).rfind("fuzz.toml:", 0) == 0);
  }
  return 0;
}
