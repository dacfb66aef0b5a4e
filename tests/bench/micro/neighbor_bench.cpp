// Neighbour search: cell-grid counting sort + CSR Verlet list (NeighborList::build) on the plain
// D/d = 5, phi = 0.2 scene at 1e3, 1e4 and 1e5 grains (pipe length 0.32, 3.2 and 32 m).
// Counter t_per_grain = wall time of one build / grains. Two cases: a rebuild of an already
// cell-sorted state (what a run does: grains moved less than skin/2 since the last sort), and a
// build from the placement order (the first build of a run). BM_NeighborRebuildThreads: the
// rebuild cut into blocks on an arena of T threads (threads inside a run), T = 1 the serial build.
#include <benchmark/benchmark.h>

#include <algorithm>

#include <tbb/task_arena.h>

#include "engine/engine.hpp"
#include "engine/neighbors.hpp"
#include "tests/bench/micro/bench_scenes.hpp"

using namespace pipeflow;

namespace {

NeighborList configured(const Scene& s) {
  NeighborList nl;
  nl.configure({s.pipe_radius(), s.pipe.length, 0.5 * s.d_ref(), first_neighbor_skin(s)}, bench::texture_of(s));
  return nl;
}

void set_counters(benchmark::State& state, const Particles& p, const NeighborList& nl) {
  state.counters["grains"] = static_cast<double>(p.size());
  state.counters["pairs_per_grain"] = static_cast<double>(nl.partner.size()) / static_cast<double>(p.size());
  state.counters["t_per_grain"] = benchmark::Counter(
      static_cast<double>(p.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_NeighborRebuild(benchmark::State& state) {
  const Scene s = bench::plain_scene(state.range(0));
  Particles p = bench::initial_state(s);
  NeighborList nl = configured(s);
  nl.build(p);  // sorted by cell from here on
  for (auto _ : state) {
    nl.build(p);
    benchmark::DoNotOptimize(nl.partner.data());
  }
  set_counters(state, p, nl);
}

void BM_NeighborFirstBuild(benchmark::State& state) {
  const Scene s = bench::plain_scene(state.range(0));
  const Particles& p0 = bench::initial_state(s);
  NeighborList nl = configured(s);
  Particles p;
  for (auto _ : state) {
    state.PauseTiming();
    p = p0;
    nl = configured(s);
    state.ResumeTiming();
    nl.build(p);
    benchmark::DoNotOptimize(nl.partner.data());
  }
  set_counters(state, p, nl);
}

void BM_NeighborRebuildThreads(benchmark::State& state) {
  const Scene s = bench::plain_scene(state.range(0));
  Particles p = bench::initial_state(s);
  NeighborList nl = configured(s);
  nl.build(p);
  const auto threads = static_cast<int>(state.range(1));
  tbb::task_arena arena(threads);
  for (auto _ : state) {
    if (threads == 1) nl.build(p);
    else arena.execute([&] { nl.build(p, static_cast<std::size_t>(threads)); });
    benchmark::DoNotOptimize(nl.partner.data());
  }
  set_counters(state, p, nl);
}

}  // namespace

BENCHMARK(BM_NeighborRebuild)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NeighborRebuildThreads)
    ->ArgsProduct({{10000, 100000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NeighborFirstBuild)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
