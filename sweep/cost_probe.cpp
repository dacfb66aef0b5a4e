#include "sweep/cost_probe.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "engine/engine.hpp"
#include "sweep/scene_run.hpp"

namespace pipeflow {

namespace {

double work_of(const Scene& s) {
  double grains = 0;
  for (auto k : s.grain_counts()) grains += static_cast<double>(k);
  return grains * static_cast<double>(s.total_steps());
}

ProbedRun probe_one(const Scene& scene, std::size_t index, double seconds) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  SceneRunner runner(scene);
  ProbedRun p{index, std::chrono::duration<double>(Clock::now() - t0).count(), 0};
  // Step in small pieces until the budget is spent or the run ends, timing the whole of each
  // advance (the steps and the samples they record, as a real run pays); the first piece also
  // builds the neighbour lists, so it is not counted.
  const std::int64_t piece = std::max<std::int64_t>(10, scene.sample_every_steps() / 4);
  runner.advance(piece);
  const auto s0 = Clock::now();
  const std::int64_t first = runner.engine().step_count();
  double spent = 0;
  while (!runner.finished() && spent < seconds) {
    runner.advance(piece);  // stops early at a sample: the steps are counted, not assumed
    spent = std::chrono::duration<double>(Clock::now() - s0).count();
  }
  const std::int64_t steps = runner.engine().step_count() - first;
  if (spent > 0 && steps > 0) p.steps_per_second = static_cast<double>(runner.particles()) * static_cast<double>(steps) / spent;
  return p;
}

}  // namespace

CostProbe probe_cost(const Campaign& c, int scenes, double seconds_per_scene) {
  CostProbe out;
  const std::size_t n = c.runs.size();
  out.runs.resize(n);
  if (n == 0) return out;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t k = 0; k < n; ++k) out.runs[k].work = work_of(c.runs[k].scene);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return out.runs[a].work < out.runs[b].work; });
  // Up to `scenes` runs evenly spaced in work order, the largest included.
  const std::size_t m = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, scenes)));
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t pos = m == 1 ? n - 1 : (n - 1) * j / (m - 1);
    const std::size_t k = order[pos];
    if (!out.probed.empty() && out.probed.back().run == k) continue;
    out.probed.push_back(probe_one(c.runs[k].scene, k, seconds_per_scene));
  }
  for (std::size_t k = 0; k < n; ++k) {
    const auto nearest = std::min_element(out.probed.begin(), out.probed.end(), [&](const auto& a, const auto& b) {
      return std::fabs(std::log(out.runs[a.run].work / out.runs[k].work)) <
             std::fabs(std::log(out.runs[b.run].work / out.runs[k].work));
    });
    const double rate = nearest->steps_per_second > 0 ? nearest->steps_per_second : 1.0;
    out.runs[k].seconds = nearest->setup_seconds + out.runs[k].work / rate;
  }
  return out;
}

double campaign_seconds(const Campaign& c, const CostProbe& p, unsigned cores) {
  const double n = std::max(1u, cores);
  double total = 0, longest = 0;
  for (std::size_t k = 0; k < p.runs.size(); ++k) {
    double grains = 0;
    for (auto g : c.runs[k].scene.grain_counts()) grains += static_cast<double>(g);
    total += p.runs[k].seconds;
    longest = std::max(longest, grains >= static_cast<double>(parallel_min_grains()) ? p.runs[k].seconds / n : p.runs[k].seconds);
  }
  return std::max(total / n, longest);
}

}  // namespace pipeflow
