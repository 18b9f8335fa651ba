// georover sim — placeholder registration until the subcommand lands.
#include <iostream>

#include "apps/georover/commands.h"

namespace georover_cli {
void register_sim(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("sim", "(not yet implemented)");
  cmd->callback([exit_code] {
    std::cerr << "georover sim: not implemented yet\n";
    *exit_code = kExitFailure;
  });
}
}  // namespace georover_cli
