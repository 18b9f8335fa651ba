// georover kinematics — placeholder registration until the subcommand lands.
#include <iostream>

#include "apps/georover/commands.h"

namespace georover_cli {
void register_kinematics(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("kinematics", "(not yet implemented)");
  cmd->callback([exit_code] {
    std::cerr << "georover kinematics: not implemented yet\n";
    *exit_code = kExitFailure;
  });
}
}  // namespace georover_cli
