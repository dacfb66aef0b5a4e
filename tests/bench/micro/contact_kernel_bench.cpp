// Per-pair cost of each contact law: Law::evaluate<Friction>() on a batch of prepared contacts
// (overlaps, rates, normals, tangential velocities and springs of the size met in the pipe
// scenes), with and without friction. Counter t_per_pair = CPU time of one evaluation (printed in s with an SI prefix).
// The kinematics (distance, normal, relative velocity) are not included: see BM_Step for the
// whole contact loop.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"
#include "engine/material.hpp"

using namespace pipeflow;

namespace {

constexpr std::size_t kBatch = 4096;  // contacts per iteration (fits in L1/L2 with the springs)

struct Batch {
  std::vector<ContactKinematics> ck;
  std::vector<Vec3> spring;
};

Batch make_batch() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  Batch b;
  for (std::size_t k = 0; k < kBatch; ++k) {
    Vec3 n(u(rng), u(rng), u(rng));
    n.normalize();
    Vec3 vt(u(rng), u(rng), u(rng));
    vt = 0.05 * (vt - vt.dot(n) * n);                       // |v_t| ~ 0.05 m/s
    const double xi = 1e-6 + 2e-5 * pos(rng);               // 1-21 um (d = 2.4 mm)
    b.ck.push_back({xi, 0.1 * u(rng), n, vt});              // |dxi/dt| <= 0.1 m/s
    Vec3 s(u(rng), u(rng), u(rng));
    b.spring.push_back(1e-6 * (s - s.dot(n) * n));
  }
  return b;
}

template <class Law>
typename Law::Params grain_pair_params() {
  Scene s;  // Table I material, d = 2.4 mm, rho = 2650
  const double r = 0.5 * s.species[0].diameter;
  const double m = s.species[0].density * 4.0 / 3.0 * kPi * r * r * r;
  const double a_n = std::is_same_v<Law, BrilliantovLaw> ? scene_dissipation(s) : 0.0;
  return Law::params(s.material, {0.5 * r, 0.5 * m}, a_n);
}

template <class Law, bool Friction>
void BM_Contact(benchmark::State& state) {
  Batch b = make_batch();
  const auto params = grain_pair_params<Law>();
  const double dt = 5e-7;
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t k = 0; k < kBatch; ++k) {
      const ContactForce f = Law::template evaluate<Friction>(params, b.ck[k], b.spring[k], dt);
      sum += f.fn;
      if constexpr (Friction) sum += f.ft.x();
    }
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
  }
  state.counters["t_per_pair"] = benchmark::Counter(
      static_cast<double>(kBatch), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(kBatch));
}

}  // namespace

BENCHMARK(BM_Contact<BrilliantovLaw, false>)->Name("BM_Contact/brilliantov/frictionless");
BENCHMARK(BM_Contact<BrilliantovLaw, true>)->Name("BM_Contact/brilliantov/friction");
BENCHMARK(BM_Contact<LiggghtsHertzLaw, false>)->Name("BM_Contact/liggghts-hertz/frictionless");
BENCHMARK(BM_Contact<LiggghtsHertzLaw, true>)->Name("BM_Contact/liggghts-hertz/friction");
