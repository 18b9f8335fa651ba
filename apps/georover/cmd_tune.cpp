// georover tune — placeholder registration until the subcommand lands.
#include <iostream>

#include "apps/georover/commands.h"

namespace georover_cli {
void register_tune(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("tune", "(not yet implemented)");
  cmd->callback([exit_code] {
    std::cerr << "georover tune: not implemented yet\n";
    *exit_code = kExitFailure;
  });
}
}  // namespace georover_cli
