#include "sweep/cost_probe.hpp"

#include <algorithm>
#include <ctime>
#include <cmath>
#include <numeric>

#include "engine/engine.hpp"
#include "engine/scene_error.hpp"
#include "sweep/scene_run.hpp"

namespace pipeflow {

namespace {

/// Processor seconds of this process [s]. The probe times in these, not in wall time: its estimate
/// is then that of cores the campaign has to itself, whatever else happens to run during `plan`,
/// and the later-cost factor, a ratio of two timings of one scene, is not skewed by another
/// process taking the core. (The probe's engines step on the calling thread, so the process's
/// time is theirs.)
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double grains_of(const Scene& s) {
  double grains = 0;
  for (auto k : s.grain_counts()) grains += static_cast<double>(k);
  return grains;
}

double work_of(const Scene& s) { return grains_of(s) * static_cast<double>(s.total_steps()); }

/// Steps per advance of the probes: small beside a sample, so that a budget is kept closely. The
/// first such piece also builds the neighbour lists and is never timed.
std::int64_t piece_of(const Scene& s) { return std::max<std::int64_t>(10, s.sample_every_steps() / 4); }

/// The simulated times [s] between which the full-size probe timed its steps.
struct Window {
  double from = 0, to = 0;
};

ProbedRun probe_one(const Scene& scene, std::size_t index, double seconds, Window& window) {
  const double t0 = cpu_seconds();
  SceneRunner runner(scene);
  ProbedRun p{index, cpu_seconds() - t0, 0, 1};
  // Step in small pieces until the budget is spent or the run ends, timing the whole of each
  // advance (the steps and the samples they record, as a real run pays).
  const std::int64_t piece = piece_of(scene);
  runner.advance(piece);
  window.from = runner.engine().time();
  const double s0 = cpu_seconds();
  const std::int64_t first = runner.engine().step_count();
  double spent = 0;
  while (!runner.finished() && spent < seconds) {
    runner.advance(piece);  // stops early at a sample: the steps are counted, not assumed
    spent = cpu_seconds() - s0;
  }
  window.to = runner.engine().time();
  const std::int64_t steps = runner.engine().step_count() - first;
  if (spent > 0 && steps > 0) p.steps_per_second = static_cast<double>(runner.particles()) * static_cast<double>(steps) / spent;
  return p;
}

/// Processor seconds a fresh run of `s` takes to step from `w.from` to `w.to` simulated seconds;
/// the median of three runs, against the timer's noise over so short a time.
double window_seconds(const Scene& s, const Window& w) {
  double t[3];
  for (double& x : t) {
    SceneRunner runner(s);
    runner.advance(piece_of(s));
    const double s0 = cpu_seconds();
    while (!runner.finished() && runner.engine().time() < w.to) runner.advance(piece_of(s));
    x = cpu_seconds() - s0;
  }
  std::sort(t, t + 3);
  return t[1];
}

/// Processor seconds a run of `s` takes from its first piece to its end, stepped for at most
/// `budget` seconds: past the budget, the rest is extrapolated at the cost per simulated second of
/// the last quarter of what was stepped (the flow's latest state).
double run_seconds(const Scene& s, double budget) {
  SceneRunner runner(s);
  runner.advance(piece_of(s));
  const double s0 = cpu_seconds();
  std::vector<std::pair<double, double>> trace;  // (simulated time [s], processor seconds since s0)
  trace.emplace_back(runner.engine().time(), 0.0);
  while (!runner.finished() && trace.back().second < budget) {
    runner.advance(piece_of(s));
    trace.emplace_back(runner.engine().time(), cpu_seconds() - s0);
  }
  const auto [t_end, w_end] = trace.back();
  if (runner.finished() || t_end >= s.time.duration) return w_end;
  const double t_start = trace.front().first;
  const double t_quarter = t_start + 0.75 * (t_end - t_start);
  const auto q = std::find_if(trace.begin(), trace.end(), [&](const auto& x) { return x.first >= t_quarter; });
  const double per_sim_second =
      q->first < t_end ? (w_end - q->second) / (t_end - q->first) : w_end / std::max(t_end - t_start, 1e-300);
  return w_end + per_sim_second * (s.time.duration - t_end);
}

/// The run's cost per simulated second over its whole duration against that over the full probe's
/// window, measured on the short copy of its pipe (or the scene itself where it is already small).
double later_cost_factor(const Scene& scene, const Window& w, double budget) {
  if (!(w.to > w.from)) return 1;
  Scene s = scene;
  short_pipe(scene, kShortPipeGrains, s);
  const double early = window_seconds(s, w) / (w.to - w.from);
  const double whole = run_seconds(s, budget) / (s.time.duration - w.from);
  return early > 0 && whole > 0 ? whole / early : 1;
}

}  // namespace

bool short_pipe(const Scene& s, double grains, Scene& out) {
  const double n = grains_of(s);
  if (!(n > 1.5 * grains)) return false;
  Scene cut = s;
  auto& p = cut.pipe;
  const double d_big = std::max(s.d_ref(), p.texture.kind == TextureKind::None ? 0.0 : s.texture_diameter());
  double length = std::max(s.pipe.length * grains / n, 4 * d_big * (1 + 1e-9));
  if (p.texture.kind == TextureKind::Helix || p.texture.kind == TextureKind::Rings)
    length = p.texture.pitch * std::ceil(length / p.texture.pitch - 1e-9);
  if (!(length < s.pipe.length)) return false;
  if (p.texture.kind == TextureKind::Random && p.texture.count > 0)
    p.texture.count = std::max<std::int64_t>(1, std::llround(static_cast<double>(p.texture.count) * length / s.pipe.length));
  p.length = length;
  std::vector<InputIssue> issues;
  validate_scene(cut, issues);
  if (!issues.empty()) return false;
  out = cut;
  return true;
}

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
    Window w;
    out.probed.push_back(probe_one(c.runs[k].scene, k, seconds_per_scene, w));
    out.probed.back().later_cost_factor = later_cost_factor(c.runs[k].scene, w, kShortPipeBudget * seconds_per_scene);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const auto nearest = std::min_element(out.probed.begin(), out.probed.end(), [&](const auto& a, const auto& b) {
      return std::fabs(std::log(out.runs[a.run].work / out.runs[k].work)) <
             std::fabs(std::log(out.runs[b.run].work / out.runs[k].work));
    });
    const double rate = nearest->steps_per_second > 0 ? nearest->steps_per_second : 1.0;
    out.runs[k].seconds = nearest->setup_seconds + out.runs[k].work / rate * nearest->later_cost_factor;
  }
  return out;
}

double campaign_seconds(const Campaign& c, const CostProbe& p, unsigned cores) {
  const double n = std::max(1u, cores);
  double total = 0, longest = 0;
  for (std::size_t k = 0; k < p.runs.size(); ++k) {
    const double grains = grains_of(c.runs[k].scene);
    total += p.runs[k].seconds;
    longest = std::max(longest, grains >= static_cast<double>(parallel_min_grains()) ? p.runs[k].seconds / n : p.runs[k].seconds);
  }
  return std::max(total / n, longest);
}

}  // namespace pipeflow
