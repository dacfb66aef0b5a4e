// A campaign's grid as runs to register, and what the planned work costs (`plan`).
#pragma once
#include "db/store.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

/// Every run of campaign `c`'s grid, each with its position in the grid.
std::vector<db::Store::NewRun> grid_runs(const Campaign& c);

/// Single-core throughput assumed when a results file has no finished runs to measure it on
/// (docs/performance.md: 3.8e7-5e7 particle-steps/s on this machine's scenes; the lower end).
inline constexpr double kDefaultThroughput = 3.5e7;

struct CostEstimate {
  double particle_steps = 0;        ///< grains x steps summed over every run
  double particle_steps_to_do = 0;  ///< the same over the runs not done yet
  double throughput_per_core = 0;   ///< particle-steps per second per core used
  bool throughput_measured = false; ///< false: kDefaultThroughput
  unsigned cores = 1;
  double wall_seconds = 0;          ///< particle_steps_to_do / throughput / cores
};

/// The cost of campaign `c` when `already_done` of its runs are done, at `measured_throughput`
/// particle-steps/s per core (0: none measured; kDefaultThroughput), on `cores` cores.
CostEstimate estimate_cost(const Campaign& c, long already_done, double measured_throughput, unsigned cores);

}  // namespace pipeflow
