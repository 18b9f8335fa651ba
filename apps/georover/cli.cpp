// The georover CLI as a whole: the subcommands, --version and the one-line error format.
#include <string>

#include "apps/georover/commands.h"
#include "apps/georover/version_info.h"
#include "core/protocol.h"

namespace georover_cli {

void register_all(CLI::App& app, int* exit_code) {
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text(), "Print the version, git revision and protocol version, and exit");
  register_reproduce(app, exit_code);
  register_kinematics(app, exit_code);
  register_tune(app, exit_code);
  register_sim(app, exit_code);
  register_scenario(app, exit_code);
  register_calibrate(app, exit_code);
  register_odometry(app, exit_code);
  register_navigate(app, exit_code);
  register_mission(app, exit_code);
  register_flash(app, exit_code);
  register_teleop(app, exit_code);
  register_replay(app, exit_code);
  register_campaign(app, exit_code);
#ifdef GEOROVER_HAVE_HIL
  register_hil(app, exit_code);
#endif
#ifdef GEOROVER_HAVE_MUJOCO
  register_crosscheck(app, exit_code);
#endif
}

std::string version_text() {
  return std::string("georover ") + kProjectVersion + " (git " + kGitRevision + ") protocol v" +
         std::to_string(int(core::proto::kProtocolVersion));
}

std::string error_line(const CLI::App& app, const std::string& message) {
  std::string line = "georover";
  // The chain of subcommands parsed so far: the error belongs to the last one.
  for (const CLI::App* sub = &app; sub != nullptr;) {
    const std::vector<CLI::App*> parsed = sub->get_subcommands();
    sub = parsed.empty() ? nullptr : parsed.back();
    if (sub) line += " " + sub->get_name();
  }
  line += ": " + message;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

}  // namespace georover_cli
