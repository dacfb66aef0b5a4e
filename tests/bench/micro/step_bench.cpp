// One full step (kick, drift, rebuild check, occasional rebuild, contact loop) of the engine as a
// run builds it, on the plain D/d = 5, phi = 0.2 scene (liggghts-hertz, dt = 5e-7 s, mu = 0.5)
// at 1e3, 1e4 and 1e5 grains. Counter t_per_grain_step = wall time of one step / grains.
// The engine is built once per size and then stepped through the benchmark's iterations, so the
// state moves on (early free fall with the first wall and pair contacts, as in a run's start).
#include <benchmark/benchmark.h>

#include "engine/engine.hpp"
#include "tests/bench/micro/bench_scenes.hpp"

using namespace pipeflow;

namespace {

void BM_Step(benchmark::State& state) {
  const Scene s = bench::plain_scene(state.range(0));
  auto e = make_engine(s, bench::initial_state(s), bench::texture_of(s));
  e->advance(100);  // past the first steps
  const std::int64_t b0 = e->neighbor_builds(), s0 = e->step_count();
  for (auto _ : state) e->advance(1);
  const double n = static_cast<double>(e->particles().size());
  state.counters["grains"] = n;
  state.counters["builds_per_1000_steps"] =
      1000.0 * static_cast<double>(e->neighbor_builds() - b0) / static_cast<double>(e->step_count() - s0);
  state.counters["t_per_grain_step"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_Step)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
