// The subcommands of the `pipeflow` binary. Each is thin: parse arguments, call a library
// function, print (text for people, --json for programs).
#pragma once
#include <CLI/CLI.hpp>

namespace pipeflow {

void add_simulate_command(CLI::App& app);
void add_collide_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_campaign_commands(CLI::App& app);
void add_cluster_commands(CLI::App& app);
void add_analyze_command(CLI::App& app);
void add_plot_commands(CLI::App& app);
void add_report_command(CLI::App& app);

}  // namespace pipeflow
