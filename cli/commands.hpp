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
/// `plot across` and `plot radial` (cmd_plot_search.cpp), registered by add_plot_commands.
void add_across_plot_command(CLI::App* plot);
void add_radial_plot_command(CLI::App* plot);
void add_report_command(CLI::App& app);

}  // namespace pipeflow
