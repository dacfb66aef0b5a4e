// A campaign's grid as runs to register, and what the planned work costs (`plan`).
#pragma once
#include "db/store.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

/// Every run of campaign `c`'s grid, each with its position in the grid.
std::vector<db::Store::NewRun> grid_runs(const Campaign& c);

/// Single-core throughput of `plan --no-probe` (the low end of docs/performance.md's scenes on this
/// machine; `plan` measures the campaign's own scenes otherwise: sweep/cost_probe.hpp).
inline constexpr double kDefaultThroughput = 3.5e7;

struct CostEstimate {
  double particle_steps = 0;        ///< grains x steps summed over every run
  double particle_steps_to_do = 0;  ///< the same over the runs not done yet
  double throughput_per_core = kDefaultThroughput;  ///< particle-steps per second per core
  unsigned cores = 1;
  double wall_seconds = 0;          ///< particle_steps_to_do / throughput / cores
};

/// The work of campaign `c` when `already_done` of its runs are done, and its wall time on
/// `cores` cores at kDefaultThroughput.
CostEstimate estimate_cost(const Campaign& c, long already_done, unsigned cores);

}  // namespace pipeflow
