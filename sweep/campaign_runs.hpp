// A campaign's runs into the results file: the whole grid (`run`) or one shard of it (`shard`),
// and what the planned work costs (`plan`).
#pragma once
#include "db/store.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

/// Registers campaign `c` with its spec, axes and runs in one transaction (db::Store::
/// register_campaign): every run, or with shards > 1 the runs whose grid position is `index`
/// (mod `shards`), so that the slices are disjoint, cover the grid, and do not depend on where the
/// jobs run. Each run keeps its position in the whole grid.
void register_campaign(db::Store& store, const Campaign& c, long shards = 1, long index = 0);

/// The runs of shard `index` of `shards` (as register_campaign registers them).
std::vector<db::Store::NewRun> shard_runs(const Campaign& c, long shards, long index);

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
