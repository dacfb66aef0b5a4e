// pipeflow: DEM parameter sweeps of granular pipe flow. See README.md.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "engine/scene_error.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"  // exit codes
#include "cli/usage_error.hpp"
#include "engine/engine.hpp"
#include "engine/simd.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pipeflow: DEM simulations of granular flow in textured periodic pipes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "pipeflow " PIPEFLOW_VERSION);
  pipeflow::add_simulate_command(app);
  pipeflow::add_collide_command(app);
  pipeflow::add_calibrate_command(app);
  pipeflow::add_campaign_commands(app);
  pipeflow::add_cluster_commands(app);
  pipeflow::add_analyze_command(app);
  pipeflow::add_plot_commands(app);
  pipeflow::add_report_command(app);
  try {
    // The environment's SIMD cap is read before any command runs: a bad PIPEFLOW_SIMD is an
    // input error of the whole process, not a failure of the runs it would start.
    pipeflow::simd_isa();
    pipeflow::parallel_min_grains();  // and PIPEFLOW_THREAD_MIN_GRAINS
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return pipeflow::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" that succeed, and a command's own exit code (status
    // --all-done, a session's closing report) comes as a CLI::RuntimeError; every other one is a
    // usage error: bad input (exit 2).
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success) || dynamic_cast<const CLI::RuntimeError*>(&e))
      return app.exit(e);
    std::fprintf(stderr, "error: %s\n", pipeflow::usage_error_text(app, e).c_str());
    return pipeflow::kExitBadInput;
  } catch (const pipeflow::InputError& e) {
    for (const auto& i : e.issues()) std::fprintf(stderr, "error: %s\n", i.text().c_str());
    return pipeflow::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return pipeflow::kExitFailed;
  }
  return 0;
}
