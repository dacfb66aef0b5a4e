// "Skip what a scene doesn't need, measured" (issue 5 item 5): the wall time of each compile-time
// specialisation against the more general build on the same scene, from the same state.
//
//   pipeflow_specialisation_bench [--runs R] [--steps N] [--warm W] [--grains G]
//                                 [--early-stop 0|1] [--only CASE]
//
// Cases (liggghts-hertz, dt = 5e-7 s, plain pipe D/d = 5, phi = 0.2, G grains, default 3125):
//   texture    Features<no texture> vs Features<texture> (texture-capable, empty texture list)
//   friction   mu = 0 scene: Features<frictionless> vs Features<friction>
//   species    one species: Features<monodisperse> vs Features<polydisperse> (species table)
//   all        make_engine (specialised) vs EngineChoice::General (every feature on)
//   rebuild    bulk-relative vs absolute neighbour-rebuild criterion (both specialised)
//   early-stop a run with stop.flux_stderr that converges vs the same run to its full duration
//              (SceneRunner, as `pipeflow simulate` runs it; the small quickstart-like pipe)
// Every timed run starts from one warmed-up state (W steps of the general engine from the
// initial placement, so that the grains are in contact with each other and the wall), steps N
// steps, and reports the stepping wall time. The R runs of a case alternate A, B, A, B, ... so
// that a change of machine load hits both sides; the median of each side and their ratio
// (general / specialised: > 1 means the specialisation is faster) are printed as Markdown.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "engine/contact/liggghts_hertz.hpp"
#include "engine/simulation.hpp"
#include "sweep/scene_run.hpp"
#include "tests/bench/micro/bench_scenes.hpp"

using namespace pipeflow;

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Timed {
  double seconds;
  std::int64_t builds;
};

/// Steps an engine N steps and returns the wall time and the list builds during them.
Timed time_steps(Engine& e, std::int64_t steps) {
  const std::int64_t b0 = e.neighbor_builds();
  const auto t0 = Clock::now();
  e.advance(steps);
  return {std::chrono::duration<double>(Clock::now() - t0).count(), e.neighbor_builds() - b0};
}

template <bool T, bool Fr, bool P>
std::unique_ptr<Engine> make(const Scene& s, const Particles& p) {
  return std::make_unique<Simulation<LiggghtsHertzLaw, Features<T, Fr, P>>>(s, p, std::vector<TextureSphere>{}, 0.0);
}

/// The state after `warm` steps of the general engine, with synchronised velocities.
Particles warmed(const Scene& s, std::int64_t warm) {
  auto e = make_engine(s, bench::initial_state(s), bench::texture_of(s), EngineChoice::General);
  e->advance(warm);
  Particles p = e->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v[i] = e->velocity(i);
    p.omega[i] = e->angular_velocity(i);
  }
  return p;
}

struct Case {
  std::string name;
  std::string a_label;  // a: the specialised side (or the run with early stop)
  std::function<Timed()> a;
  std::string b_label;  // b: the general side
  std::function<Timed()> b;
};

void report(const Case& c, const std::vector<Timed>& ta, const std::vector<Timed>& tb, const std::string& unit_note) {
  std::vector<double> sa, sb;
  for (const auto& t : ta) sa.push_back(t.seconds);
  for (const auto& t : tb) sb.push_back(t.seconds);
  const double ma = median(sa), mb = median(sb);
  std::printf("| %s | %s | %.3f | %s | %.3f | **%.3f** | %lld / %lld |\n", c.name.c_str(), c.a_label.c_str(), ma,
              c.b_label.c_str(), mb, mb / ma, static_cast<long long>(ta.front().builds),
              static_cast<long long>(tb.front().builds));
  std::fprintf(stderr, "%s all runs (s): A", c.name.c_str());
  for (double x : sa) std::fprintf(stderr, " %.3f", x);
  std::fprintf(stderr, "; B");
  for (double x : sb) std::fprintf(stderr, " %.3f", x);
  std::fprintf(stderr, "%s\n", unit_note.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  std::int64_t steps = 20000, warm = 100000;
  long grains = 3125;
  bool early = true;
  std::string only;
  for (int k = 1; k < argc; ++k) {
    auto next = [&]() -> const char* {
      if (k + 1 >= argc) { std::fprintf(stderr, "missing value after %s\n", argv[k]); std::exit(2); }
      return argv[++k];
    };
    if (!std::strcmp(argv[k], "--runs")) runs = std::atoi(next());
    else if (!std::strcmp(argv[k], "--steps")) steps = std::atoll(next());
    else if (!std::strcmp(argv[k], "--warm")) warm = std::atoll(next());
    else if (!std::strcmp(argv[k], "--grains")) grains = std::atol(next());
    else if (!std::strcmp(argv[k], "--early-stop")) early = std::atoi(next()) != 0;
    else if (!std::strcmp(argv[k], "--only")) only = next();
    else { std::fprintf(stderr, "usage: %s [--runs R] [--steps N] [--warm W] [--grains G] [--early-stop 0|1] [--only CASE]\n", argv[0]); return 2; }
  }
  if (runs < 1 || steps < 1) return 2;

  const Scene s = bench::plain_scene(grains, 0.5), s0 = bench::plain_scene(grains, 0.0);
  std::fprintf(stderr, "warming up %ld grains for %lld steps...\n", grains, static_cast<long long>(warm));
  const Particles p = warmed(s, warm), p0 = warmed(s0, warm);

  std::vector<Case> cases = {
      {"texture (plain scene, mu = 0.5)", "no texture", [&] { auto e = make<false, true, false>(s, p); return time_steps(*e, steps); },
       "texture-capable", [&] { auto e = make<true, true, false>(s, p); return time_steps(*e, steps); }},
      {"friction (mu = 0 scene)", "frictionless", [&] { auto e = make<false, false, false>(s0, p0); return time_steps(*e, steps); },
       "friction-capable", [&] { auto e = make<false, true, false>(s0, p0); return time_steps(*e, steps); }},
      {"species (one species)", "monodisperse", [&] { auto e = make<false, true, false>(s, p); return time_steps(*e, steps); },
       "polydisperse path", [&] { auto e = make<false, true, true>(s, p); return time_steps(*e, steps); }},
      {"all (plain, mu = 0.5, one species)", "make_engine", [&] { auto e = make_engine(s, p, {}); return time_steps(*e, steps); },
       "EngineChoice::General", [&] { auto e = make_engine(s, p, {}, EngineChoice::General); return time_steps(*e, steps); }},
      {"rebuild criterion (plain)", "bulk-relative", [&] { auto e = make_engine(s, p, {}); return time_steps(*e, steps); },
       "absolute", [&] {
         auto e = make_engine(s, p, {});
         e->set_rebuild_criterion(RebuildCriterion::Absolute);
         return time_steps(*e, steps);
       }},
  };
  // Early stop: a short plain pipe (L = 0.1 m, phi = 0.3, ~470 grains) whose flux converges.
  Scene es = scene_from_json(Json::parse(R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,
      "pipe":{"length":0.1,"aspect_ratio":5},"time":{"duration":1.0,"transient":0.2,"sample_interval":0.001}})"));
  Scene es_stop = es;
  es_stop.stop.flux_stderr = 2e-4;
  auto run_of = [](const Scene& sc) {
    SceneRunner r(sc);
    while (r.advance()) {
    }
    const RunSummary sum = r.summary();
    std::fprintf(stderr, "  early-stop run: stop %s at t = %.3f s, %.4g s stepping, flux %.4g +- %.2g kg/s\n",
                 sum.stop_reason.c_str(), sum.sim_time, sum.wall_seconds, sum.mass_flux.mean, sum.mass_flux.stderr_);
    return Timed{sum.wall_seconds, sum.steps};
  };
  if (early)
    cases.push_back({"early stop (flux_stderr 2e-4 kg/s; L = 0.1 m, phi = 0.3, 1 s)", "stops when converged",
                     [&] { return run_of(es_stop); }, "full duration", [&] { return run_of(es); }});

  std::printf("| case | A (specialised) | A median [s] | B (general) | B median [s] | **B / A** | builds (or steps) A / B |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& c : cases) {
    if (!only.empty() && c.name.rfind(only, 0) != 0) continue;
    std::vector<Timed> ta, tb;
    for (int r = 0; r < runs; ++r) {
      ta.push_back(c.a());
      tb.push_back(c.b());
    }
    report(c, ta, tb, "");
  }
  std::printf("\n%ld grains, %lld steps per timed run after %lld warm-up steps, median of %d alternating runs\n", grains,
              static_cast<long long>(steps), static_cast<long long>(warm), runs);
  return 0;
}
