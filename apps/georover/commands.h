#pragma once
/// \file commands.h
/// Each georover subcommand lives in its own file and registers itself on the CLI11 app here.
/// A subcommand parses its options and wires the layers together, nothing more.
#include <CLI/CLI.hpp>
#include <nlohmann/json_fwd.hpp>

namespace sim {
struct RunSummary;
}

namespace georover_cli {

/// Exit codes shared by all subcommands (the README lists them).
enum ExitCode : int {
  kExitOk = 0,          ///< done
  kExitFailure = 1,     ///< the run failed (an I/O error, the firmware halted, an internal error)
  kExitBadInput = 2,    ///< a bad option, argument or scenario file: one line on stderr, nothing was run
  kExitInfeasible = 3,  ///< a well-formed request that cannot be met (e.g. a target the supply cannot reach)
};

/// Builds the whole CLI on `app`: every subcommand below, --version, one subcommand required.
/// Used by main() and by the tests that enumerate the options.
void register_all(CLI::App& app, int* exit_code);

/// The --version line: "georover 0.1.0 (git 1a2b3c4d5e[-dirty]) protocol v2".
std::string version_text();

/// The line a parse or run error is printed as: "georover sim: <message>" — the words of the subcommand
/// that was being parsed (found from `app`), one line (newlines in `message` become spaces).
std::string error_line(const CLI::App& app, const std::string& message);

/// Registers a subcommand; the callback sets `*exit_code` when the subcommand runs.
void register_reproduce(CLI::App& app, int* exit_code);
void register_kinematics(CLI::App& app, int* exit_code);
void register_tune(CLI::App& app, int* exit_code);
void register_sim(CLI::App& app, int* exit_code);
void register_scenario(CLI::App& app, int* exit_code);
void register_calibrate(CLI::App& app, int* exit_code);
void register_odometry(CLI::App& app, int* exit_code);
void register_navigate(CLI::App& app, int* exit_code);
void register_mission(CLI::App& app, int* exit_code);
void register_flash(CLI::App& app, int* exit_code);
void register_teleop(CLI::App& app, int* exit_code);
void register_replay(CLI::App& app, int* exit_code);
void register_campaign(CLI::App& app, int* exit_code);
#ifdef GEOROVER_HAVE_HIL
void register_hil(CLI::App& app, int* exit_code);
#endif
#ifdef GEOROVER_HAVE_MUJOCO
void register_crosscheck(CLI::App& app, int* exit_code);  ///< cmd_crosscheck.cpp (MuJoCo found)
#endif

/// The summary keys of `georover sim --json` (cmd_sim.cpp), shared with `georover hil --json`.
nlohmann::json sim_summary_json(const sim::RunSummary& summary);

}  // namespace georover_cli
