#include "sweep/scene_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/texture.hpp"

namespace pipeflow {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
std::string eta_text(double s) {
  char buf[64];
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::fmod(s, 60));
  else std::snprintf(buf, sizeof buf, "%.1fh", s / 3600);
  return buf;
}
}  // namespace

RunOutcome run_scene(const Scene& scene, const RunHooks& hooks) {
  const auto t_setup = Clock::now();
  RunOutcome out{RunSummary{}, Recorder(scene), make_texture(scene), Particles{}};
  InitialState init = make_initial_state(scene, out.texture);
  out.initial = init.particles;
  auto engine = make_engine(scene, std::move(init.particles), out.texture);
  RunSummary& s = out.summary;
  s.setup_seconds = seconds_since(t_setup);
  s.particles = static_cast<std::int64_t>(engine->particles().size());
  s.texture_spheres = static_cast<std::int64_t>(out.texture.size());
  s.achieved_volume_fraction = init.achieved_fraction;
  s.initial_max_overlap_ratio = init.max_overlap_ratio;
  s.dissipation_a_n = engine->dissipation();
  s.engine_variant = engine->variant().describe();
  for (double m : engine->particles().mass) s.total_mass += m;

  const std::int64_t total = scene.total_steps(), every = scene.sample_every_steps();
  double stepping = 0, max_overlap = 0;
  auto last_report = Clock::now();
  std::int64_t next_hook = hooks.every_steps > 0 ? 0 : -1;
  if (next_hook == 0 && hooks.on_every) {
    hooks.on_every(*engine);
    next_hook = hooks.every_steps;
  }
  while (engine->step_count() < total) {
    const std::int64_t now = engine->step_count();
    std::int64_t target = std::min(total, (now / every + 1) * every);
    if (next_hook > 0) target = std::min(target, next_hook);
    const auto t0 = Clock::now();
    engine->advance(target - now);
    stepping += seconds_since(t0);
    if (engine->step_count() % every == 0 || engine->step_count() == total) {
      out.recorder.record(*engine);
      max_overlap = std::max(max_overlap, out.recorder.samples.back().max_overlap_ratio);
      if (hooks.on_sample) hooks.on_sample(*engine, out.recorder);
    }
    if (next_hook > 0 && engine->step_count() == next_hook) {
      if (hooks.on_every) hooks.on_every(*engine);
      next_hook += hooks.every_steps;
    }
    if (hooks.progress_seconds > 0 && seconds_since(last_report) > hooks.progress_seconds) {
      last_report = Clock::now();
      const double frac = static_cast<double>(engine->step_count()) / static_cast<double>(total);
      const double rate = static_cast<double>(engine->step_count()) * static_cast<double>(s.particles) / stepping;
      std::fprintf(stderr, "pipeflow: t = %.4g / %.4g s (%.1f%%), %.3g particle-steps/s, ETA %s\n",
                   engine->time(), scene.time.duration, 100 * frac, rate,
                   eta_text(stepping / frac * (1 - frac)).c_str());
    }
  }
  s.steps = engine->step_count();
  s.sim_time = engine->time();
  s.wall_seconds = stepping;
  s.particle_steps_per_second =
      stepping > 0 ? static_cast<double>(s.steps) * static_cast<double>(s.particles) / stepping : 0;
  std::vector<double> window;
  for (const auto& x : out.recorder.samples)
    if (x.time >= scene.time.transient - 1e-12) window.push_back(x.mass_flux);
  s.mass_flux = batch_means(window);
  s.mass_flux_final = out.recorder.samples.empty() ? mass_flux(*engine) : out.recorder.samples.back().mass_flux;
  s.max_overlap_ratio = max_overlap;
  s.neighbor_builds = engine->neighbor_builds();
  return out;
}

Json summary_to_json(const RunSummary& s) {
  return Json{{"particles", s.particles},
              {"texture_spheres", s.texture_spheres},
              {"steps", s.steps},
              {"sim_time", s.sim_time},
              {"wall_seconds", s.wall_seconds},
              {"setup_seconds", s.setup_seconds},
              {"particle_steps_per_second", s.particle_steps_per_second},
              {"total_mass", s.total_mass},
              {"mass_flux_mean", s.mass_flux.mean},
              {"mass_flux_stderr", s.mass_flux.stderr_},
              {"mass_flux_batches", s.mass_flux.batches},
              {"mass_flux_final", s.mass_flux_final},
              {"max_overlap_ratio", s.max_overlap_ratio},
              {"achieved_volume_fraction", s.achieved_volume_fraction},
              {"initial_max_overlap_ratio", s.initial_max_overlap_ratio},
              {"dissipation_a_n", s.dissipation_a_n},
              {"neighbor_builds", s.neighbor_builds},
              {"engine_variant", s.engine_variant}};
}

}  // namespace pipeflow
