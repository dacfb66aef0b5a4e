// One full step (kick, drift, rebuild check, occasional rebuild, contact loop) of the engine as a
// run builds it, on the plain D/d = 5, phi = 0.2 scene (liggghts-hertz, dt = 5e-7 s, mu = 0.5)
// at 1e3, 1e4 and 1e5 grains. Counter t_per_grain_step = wall time of one step / grains.
// The engine is built once per size and then stepped through the benchmark's iterations, so the
// state moves on (early free fall with the first wall and pair contacts, as in a run's start).
// BM_StepWarm/<0|1>: the same on scene A (3125 grains) from a state after 0.05 s of flow, with
// the Brilliantov (0) or the liggghts-hertz (1) law: the contact-rich step.
// BM_StepThreads/<grains>/<mode>: 200 steps per iteration on the plain scene; mode 0 the serial
// step, 1 the chunked step (Engine::set_threads(2)) run on an arena of one thread (the chunked
// code's own cost, docs/performance.md "Issue 16: threads inside a run"), 2 the chunked step on 2 threads.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <map>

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

/// Scene A (3125 grains) after 0.05 s of flow (1e5 steps of the general engine from the
/// placement), velocities synchronised: the grains are in contact with each other and the wall.
const Particles& warm_state(const Scene& s) {
  static std::map<int, Particles> cache;
  const int key = static_cast<int>(s.contact_model);
  auto it = cache.find(key);
  if (it == cache.end()) {
    auto e = make_engine(s, bench::initial_state(s), bench::texture_of(s), EngineChoice::General);
    e->advance(100000);
    Particles p = e->particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.v[i] = e->velocity(i);
      p.omega[i] = e->angular_velocity(i);
    }
    it = cache.emplace(key, std::move(p)).first;
  }
  return it->second;
}

/// One step from the warmed state; range(0) = 0: brilliantov, 1: liggghts-hertz (mu = 0.5).
void BM_StepWarm(benchmark::State& state) {
  Scene s = bench::plain_scene(3125);
  s.contact_model = state.range(0) ? ContactModel::LiggghtsHertz : ContactModel::Brilliantov;
  auto e = make_engine(s, warm_state(s), {});
  const std::int64_t b0 = e->neighbor_builds(), s0 = e->step_count();
  std::int64_t contacts = 0;
  for (auto _ : state) {
    e->advance(1);
    contacts += e->last_counters().pair_contacts + e->last_counters().wall_contacts;
  }
  const double n = static_cast<double>(e->particles().size());
  const double steps = static_cast<double>(e->step_count() - s0);
  state.SetLabel(to_string(s.contact_model));
  state.counters["grains"] = n;
  state.counters["contacts_per_grain"] = static_cast<double>(contacts) / steps / n;
  state.counters["builds_per_1000_steps"] = 1000.0 * static_cast<double>(e->neighbor_builds() - b0) / steps;
  state.counters["t_per_grain_step"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_StepThreads(benchmark::State& state) {
  const Scene s = bench::plain_scene(state.range(0));
  const int mode = static_cast<int>(state.range(1));
  auto e = make_engine(s, bench::initial_state(s), bench::texture_of(s));
  e->advance(100);
  if (mode > 0) e->set_threads(2, 0);
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 2);
  tbb::task_arena arena(mode == 2 ? 2 : 1);
  for (auto _ : state) arena.execute([&] { e->advance(200); });
  const double n = static_cast<double>(e->particles().size());
  state.SetLabel(mode == 0 ? "serial" : mode == 1 ? "chunked, 1 thread" : "chunked, 2 threads");
  state.counters["grains"] = n;
  state.counters["t_per_grain_step"] = benchmark::Counter(
      200 * n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_StepThreads)->ArgsProduct({{16000, 100000}, {0, 1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Step)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepWarm)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
