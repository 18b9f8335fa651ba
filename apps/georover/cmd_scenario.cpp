// georover scenario — list, print and check scenarios; print the documented key table.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/scenario_arg.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {
namespace {
struct ScenarioArgs {
  std::string name;  // show
  std::string file;  // check
  bool list_json = false;
  bool check_json = false;
};
}  // namespace

void register_scenario(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<ScenarioArgs>();
  auto* cmd = app.add_subcommand("scenario", "Scenario files: list the embedded ones, print one, check one, document the keys");
  cmd->require_subcommand(1);
  auto* list = cmd->add_subcommand("list", "Names and descriptions of the embedded scenarios");
  list->add_flag("--json", a->list_json, "Print [{name, description, source, duration_s}] as JSON");
  list->callback([a, exit_code] {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& name : sim::embedded_scenario_names()) {
      const sim::Scenario s = sim::load_scenario_text(sim::embedded_scenario_text(name), "<embedded>/" + name + ".toml");
      if (a->list_json)
        j.push_back({{"name", name}, {"description", s.description}, {"source", s.source}, {"duration_s", s.duration_s}});
      else
        std::printf("%-16s %s\n", name.c_str(), s.description.c_str());
    }
    if (a->list_json) std::cout << j.dump(2) << "\n";
    *exit_code = kExitOk;
  });
  auto* show = cmd->add_subcommand("show", "Print an embedded scenario's TOML (a starting point for your own)");
  show->add_option("name", a->name, "Embedded scenario name")->required();
  show->callback([a, exit_code] {
    const std::string text = sim::embedded_scenario_text(a->name);
    if (text.empty()) {
      std::cerr << "georover scenario show: no embedded scenario '" << a->name << "' (see: georover scenario list)\n";
      *exit_code = kExitBadInput;
      return;
    }
    // show prints only embedded scenarios; say so when a file of that name is what `sim NAME` would run.
    const std::string note = scenario_name_note(a->name);
    if (note.rfind("using the file", 0) == 0)
      std::cerr << "georover scenario show: note: printing the embedded scenario '" << a->name << "'; `georover sim "
                << a->name << "` would run the file ./" << a->name << "\n";
    std::cout << text;
    *exit_code = kExitOk;
  });
  auto* check = cmd->add_subcommand("check", "Load a scenario and report the first problem as file:line: key: message");
  check->add_option("scenario", a->file, "Scenario file or embedded name")->required();
  check->add_flag("--json", a->check_json,
                  "Print {\"ok\": true, \"file\", \"name\", \"duration_s\", \"drive_segments\"} or "
                  "{\"ok\": false, \"error\": {\"file\", \"line\", \"key\", \"message\"}}");
  check->callback([a, exit_code] {
    nlohmann::json j;
    try {
      const sim::Scenario s = load_scenario_arg(a->file, "georover scenario check");
      j = {{"ok", true}, {"file", s.source}, {"name", s.name}, {"duration_s", s.duration_s}, {"drive_segments", s.drive.size()}};
      if (!a->check_json)
        std::printf("%s: ok (%s, %.3g s, %zu drive segments)\n", s.source.c_str(), s.name.c_str(), s.duration_s,
                    s.drive.size());
      *exit_code = kExitOk;
    } catch (const sim::ScenarioError& e) {
      std::cerr << e.what() << "\n";  // the one line, also with --json
      j = {{"ok", false},
           {"error",
            {{"file", e.file()},
             {"line", e.line() > 0 ? nlohmann::json(e.line()) : nlohmann::json(nullptr)},
             {"key", e.key().empty() ? nlohmann::json(nullptr) : nlohmann::json(e.key())},
             {"message", e.message()}}}};
      *exit_code = kExitBadInput;
    }
    if (a->check_json) std::cout << j.dump(2) << "\n";
  });
  auto* keys = cmd->add_subcommand("keys", "Every scenario key with type, unit, default and range (Markdown)");
  keys->callback([exit_code] {
    std::cout << sim::scenario_keys_markdown();
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
