#include "sweep/campaign_runs.hpp"

namespace pipeflow {

std::vector<db::Store::NewRun> grid_runs(const Campaign& c) {
  std::vector<db::Store::NewRun> out;
  for (std::size_t k = 0; k < c.runs.size(); ++k) {
    const auto& r = c.runs[k];
    db::Store::NewRun n{r.run_id, r.params.dump(), {}, static_cast<std::int64_t>(k)};
    for (const auto& [path, value] : r.grid_values) n.grid_values[path] = value.dump();
    out.push_back(std::move(n));
  }
  return out;
}

CostEstimate estimate_cost(const Campaign& c, long already_done, unsigned cores) {
  CostEstimate e;
  e.cores = std::max(1u, cores);
  for (const auto& r : c.runs) {
    double grains = 0;
    for (auto k : r.scene.grain_counts()) grains += static_cast<double>(k);
    e.particle_steps += grains * static_cast<double>(r.scene.total_steps());
  }
  // Runs of a grid cost about the same on average: the work to do is the done fraction's rest.
  if (!c.runs.empty())
    e.particle_steps_to_do = e.particle_steps * static_cast<double>(static_cast<long>(c.runs.size()) - already_done) /
                             static_cast<double>(c.runs.size());
  e.wall_seconds = e.particle_steps_to_do / e.throughput_per_core / e.cores;
  return e;
}

}  // namespace pipeflow
