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

/// Exit codes shared by all subcommands.
enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2 };

/// Registers a subcommand; the callback sets `*exit_code` when the subcommand runs.
void register_reproduce(CLI::App& app, int* exit_code);
void register_kinematics(CLI::App& app, int* exit_code);
void register_tune(CLI::App& app, int* exit_code);
void register_sim(CLI::App& app, int* exit_code);
void register_scenario(CLI::App& app, int* exit_code);
#ifdef GEOROVER_HAVE_HIL
void register_hil(CLI::App& app, int* exit_code);
#endif

/// The summary keys of `georover sim --json` (cmd_sim.cpp), shared with `georover hil --json`.
nlohmann::json sim_summary_json(const sim::RunSummary& summary);

}  // namespace georover_cli
