// georover scenario — list, print and check scenarios; print the documented key table.
#include <cstdio>
#include <iostream>

#include "apps/georover/commands.h"
#include "sim/scenario.h"

namespace georover_cli {

void register_scenario(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("scenario", "Scenario files: list the embedded ones, print one, check one, document the keys");
  cmd->require_subcommand(1);
  auto* list = cmd->add_subcommand("list", "Names and descriptions of the embedded scenarios");
  list->callback([exit_code] {
    for (const auto& name : sim::embedded_scenario_names()) {
      const sim::Scenario s = sim::load_scenario(name);
      std::printf("%-16s %s\n", name.c_str(), s.description.c_str());
    }
    *exit_code = kExitOk;
  });
  auto name = std::make_shared<std::string>();
  auto* show = cmd->add_subcommand("show", "Print an embedded scenario's TOML (a starting point for your own)");
  show->add_option("name", *name, "Embedded scenario name")->required();
  show->callback([name, exit_code] {
    const std::string text = sim::embedded_scenario_text(*name);
    if (text.empty()) {
      std::cerr << "georover scenario show: no embedded scenario '" << *name << "' (see: georover scenario list)\n";
      *exit_code = kExitBadInput;
      return;
    }
    std::cout << text;
    *exit_code = kExitOk;
  });
  auto file = std::make_shared<std::string>();
  auto* check = cmd->add_subcommand("check", "Load a scenario and report the first problem as file:line: key: message");
  check->add_option("scenario", *file, "Scenario file or embedded name")->required();
  check->callback([file, exit_code] {
    try {
      const sim::Scenario s = sim::load_scenario(*file);
      std::printf("%s: ok (%s, %.3g s, %zu drive segments)\n", s.source.c_str(), s.name.c_str(), s.duration_s, s.drive.size());
      *exit_code = kExitOk;
    } catch (const sim::ScenarioError& e) {
      std::cerr << e.what() << "\n";
      *exit_code = kExitBadInput;
    }
  });
  auto* keys = cmd->add_subcommand("keys", "Every scenario key with type, unit, default and range (Markdown)");
  keys->callback([exit_code] {
    std::cout << sim::scenario_keys_markdown();
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
