// "Skip what a scene doesn't need, measured" (issue 5 item 5): the wall time of each compile-time
// specialisation against the more general build on the same scene, from the same state.
//
//   pipeflow_specialisation_bench [--runs R] [--steps N] [--warm W] [--grains G] [--helix]
//                                 [--early-stop 0|1] [--only CASE]
//
// Cases (liggghts-hertz, dt = 5e-7 s, plain pipe D/d = 5, phi = 0.2, G grains, default 3125):
//   texture    Features<no texture> vs Features<texture> (texture-capable, empty texture list)
//   friction   mu = 0 scene: Features<frictionless> vs Features<friction>
//   species    one species: Features<monodisperse> vs Features<polydisperse> (species table)
//   all        make_engine (specialised) vs EngineChoice::General (every feature on)
//   rebuild    bulk-relative vs absolute neighbour-rebuild criterion (both specialised)
//   --helix    the 50 mm helix wall of scene B instead (friction, species and all only; the
//              texture list and the absolute rebuild criterion on both sides): more contacts
//   early-stop a run with stop.flux_stderr that converges vs the same run to its full duration
//              (SceneRunner, as `pipeflow simulate` runs it, sampling included; the quickstart
//              helix pipe, 469 grains, 0.6 s; the count column is the steps run)
// Every timed run starts from one warmed-up state (W steps of the general engine from the
// initial placement; its contact counts are printed: the plain column is still dilute), steps N
// steps, and reports the stepping CPU time of the thread (and the wall time: on a loaded machine
// the wall time includes waiting for a core). The R runs of a case alternate in pairs A B, B A,
// A B, ... so that a change of machine load hits both sides; printed as Markdown: the median of
// each side and their ratio (general / specialised: > 1 means the specialisation is faster),
// the median of the paired ratios B_k / A_k, the ratio of the minima, the ratio of wall medians.
#include <algorithm>
#include <chrono>
#include <ctime>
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
  double seconds;      ///< wall time [s]
  double cpu_seconds;  ///< CPU time of this thread [s] (less sensitive to a loaded machine)
  std::int64_t builds;
};

double thread_cpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Times f(); returns wall and CPU seconds and the count f() returns.
template <class Fn>
Timed timed(Fn&& f) {
  const auto t0 = Clock::now();
  const double c0 = thread_cpu();
  const std::int64_t count = f();
  return {std::chrono::duration<double>(Clock::now() - t0).count(), thread_cpu() - c0, count};
}

/// Steps an engine N steps; the count is the number of list builds during them.
Timed time_steps(Engine& e, std::int64_t steps) {
  const std::int64_t b0 = e.neighbor_builds();
  return timed([&] {
    e.advance(steps);
    return e.neighbor_builds() - b0;
  });
}

template <bool T, bool Fr, bool P>
std::unique_ptr<Engine> make(const Scene& s, const Particles& p) {
  return std::make_unique<Simulation<LiggghtsHertzLaw, Features<T, Fr, P>>>(s, p, bench::texture_of(s), 0.0);
}

/// The state after `warm` steps of the general engine, with synchronised velocities; prints the
/// contacts per grain and step over the last 1000 of them.
Particles warmed(const Scene& s, std::int64_t warm) {
  auto e = make_engine(s, bench::initial_state(s), bench::texture_of(s), EngineChoice::General);
  e->advance(std::max<std::int64_t>(0, warm - 1000));
  double pairs = 0, walls = 0;
  for (int k = 0; k < 1000 && e->step_count() < warm; ++k) {
    e->advance(1);
    pairs += static_cast<double>(e->last_counters().pair_contacts);
    walls += static_cast<double>(e->last_counters().wall_contacts + e->last_counters().texture_contacts);
  }
  const double per = 1000.0 * static_cast<double>(e->particles().size());
  std::fprintf(stderr, "warm state (mu = %g): %.4f grain-grain and %.4f wall/texture contacts per grain\n",
               s.material.friction, pairs / per, walls / per);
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

void report(const Case& c, const std::vector<Timed>& ta, const std::vector<Timed>& tb) {
  std::vector<double> ca, cb, wa, wb;
  for (const auto& t : ta) ca.push_back(t.cpu_seconds), wa.push_back(t.seconds);
  for (const auto& t : tb) cb.push_back(t.cpu_seconds), wb.push_back(t.seconds);
  const double ma = median(ca), mb = median(cb), mwa = median(wa), mwb = median(wb);
  std::vector<double> paired;  // B_k / A_k of runs taken back to back (similar machine load)
  for (std::size_t k = 0; k < ca.size(); ++k) paired.push_back(cb[k] / ca[k]);
  const double mina = *std::min_element(ca.begin(), ca.end()), minb = *std::min_element(cb.begin(), cb.end());
  std::printf("| %s | %s | %.3f | %s | %.3f | **%.3f** | %.3f | %.3f | %.3f | %lld / %lld |\n", c.name.c_str(),
              c.a_label.c_str(), ma, c.b_label.c_str(), mb, mb / ma, median(paired), minb / mina, mwb / mwa,
              static_cast<long long>(ta.front().builds), static_cast<long long>(tb.front().builds));
  std::fprintf(stderr, "%s: CPU s A", c.name.c_str());
  for (double x : ca) std::fprintf(stderr, " %.3f", x);
  std::fprintf(stderr, ", B");
  for (double x : cb) std::fprintf(stderr, " %.3f", x);
  std::fprintf(stderr, "; wall s A");
  for (double x : wa) std::fprintf(stderr, " %.3f", x);
  std::fprintf(stderr, ", B");
  for (double x : wb) std::fprintf(stderr, " %.3f", x);
  std::fprintf(stderr, "\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  std::int64_t steps = 20000, warm = 100000;
  long grains = 3125;
  bool early = true, helix = false;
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
    else if (!std::strcmp(argv[k], "--helix")) helix = true;
    else { std::fprintf(stderr, "usage: %s [--runs R] [--steps N] [--warm W] [--grains G] [--helix] [--early-stop 0|1] [--only CASE]\n", argv[0]); return 2; }
  }
  if (runs < 1 || steps < 1) return 2;

  const Scene s = bench::plain_scene(grains, 0.5, helix), s0 = bench::plain_scene(grains, 0.0, helix);
  std::fprintf(stderr, "warming up %ld grains for %lld steps...\n", grains, static_cast<long long>(warm));
  const Particles p = warmed(s, warm), p0 = warmed(s0, warm);

  std::vector<Case> cases;
  if (helix) cases = {
      {"friction (helix, mu = 0 scene)", "frictionless", [&] { auto e = make<true, false, false>(s0, p0); return time_steps(*e, steps); },
       "friction-capable", [&] { auto e = make<true, true, false>(s0, p0); return time_steps(*e, steps); }},
      {"species (helix, one species)", "monodisperse", [&] { auto e = make<true, true, false>(s, p); return time_steps(*e, steps); },
       "polydisperse path", [&] { auto e = make<true, true, true>(s, p); return time_steps(*e, steps); }},
      {"all (helix, mu = 0.5, one species)", "make_engine", [&] { auto e = make_engine(s, p, bench::texture_of(s)); return time_steps(*e, steps); },
       "EngineChoice::General", [&] { auto e = make_engine(s, p, bench::texture_of(s), EngineChoice::General); return time_steps(*e, steps); }},
  };
  else cases = {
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
  // Early stop: a short helix pipe (the quickstart shape: L = 0.1 m, 50 mm helix, phi = 0.3,
  // 469 grains, 0.6 s) whose flux is steady (~0.047 kg/s) after ~0.15 s; stop once the standard
  // error of the mean flux over [0.2 s, t] is 1 % of it. (A plain pipe accelerates: no steady flux.)
  Scene es = scene_from_json(Json::parse(R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,
      "pipe":{"length":0.1,"aspect_ratio":5,"texture":{"kind":"helix","pitch":0.05}},
      "time":{"duration":0.6,"transient":0.2,"sample_interval":0.001}})"));
  Scene es_stop = es;
  es_stop.stop.flux_stderr = 5e-4;
  auto run_of = [](const Scene& sc) {
    SceneRunner r(sc);  // placement and engine construction: not timed
    RunSummary sum;
    Timed t = timed([&] {
      while (r.advance()) {
      }
      sum = r.summary();
      return sum.steps;
    });
    std::fprintf(stderr, "  early-stop run: stop %s at t = %.3f s, %.4g s stepping, flux %.4g +- %.2g kg/s\n",
                 sum.stop_reason.c_str(), sum.sim_time, sum.wall_seconds, sum.mass_flux.mean, sum.mass_flux.stderr_);
    return t;
  };
  if (early)
    cases.push_back({"early stop (flux_stderr 5e-4 kg/s; helix L = 0.1 m, phi = 0.3, 0.6 s)", "stops when converged",
                     [&] { return run_of(es_stop); }, "full duration", [&] { return run_of(es); }});

  std::printf("| case | A (specialised) | A median CPU [s] | B (general) | B median CPU [s] | **B / A** (medians, CPU) |"
              " median of paired B_k / A_k | B / A (minima) | B / A (wall medians) | builds (or steps) A / B |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& c : cases) {
    if (!only.empty() && c.name.rfind(only, 0) != 0) continue;
    std::vector<Timed> ta, tb;
    for (int r = 0; r < runs; ++r) {  // A B, B A, A B, ...: neither side always goes first
      if (r % 2 == 0) {
        ta.push_back(c.a());
        tb.push_back(c.b());
      } else {
        tb.push_back(c.b());
        ta.push_back(c.a());
      }
    }
    report(c, ta, tb);
  }
  std::printf("\n%ld grains, %lld steps per timed run after %lld warm-up steps, median of %d alternating runs\n", grains,
              static_cast<long long>(steps), static_cast<long long>(warm), runs);
  return 0;
}
