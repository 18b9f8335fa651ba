#pragma once
/// \file scenario_arg.h
/// The SCENARIO argument of `georover sim`, `hil` and `scenario show|check`: a file path or the name of an
/// embedded scenario (sim::load_scenario decides: an existing file first, else an embedded name, with or
/// without ".toml"). When a bare name fits both, the user is told which one is used.
#include <string>

#include "sim/scenario/scenario.h"

namespace georover_cli {

/// The note for an argument that names both a file in the current folder and an embedded scenario, e.g.
/// "using the file ./mine_gallery.toml, not the embedded scenario 'mine_gallery'", or
/// "using the embedded scenario 'mine_gallery', not the file ./mine_gallery.toml (give ./mine_gallery.toml to use
/// the file)"; "" when the argument is not ambiguous.
std::string scenario_name_note(const std::string& arg);

/// Loads the scenario `arg` names (sim::load_scenario), first printing "<prefix>: note: <scenario_name_note>"
/// on stderr when there is a note. Throws sim::ScenarioError as sim::load_scenario does.
sim::Scenario load_scenario_arg(const std::string& arg, const std::string& prefix);

}  // namespace georover_cli
