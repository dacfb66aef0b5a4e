#include "sweep/scene_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "engine/material.hpp"
#include "engine/texture.hpp"

namespace pipeflow {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// "FLOWRUN3": the runner's fastest approach speed and smallest and largest steps, the engine
// checkpoint is format 4 (its variable-step clock) or later (engine.cpp refuses the ones it no
// longer reads). "FLOWRUN2" (radial profiles and onset counts, engine format 3) and "FLOWRUN1"
// (before them) are refused by name; the run then restarts from t = 0.
constexpr std::uint64_t kRunnerMagic = 0x33'4e'55'52'57'4f'4c'46ull;         // "FLOWRUN3"
constexpr std::uint64_t kRunnerMagicFormat2 = 0x32'4e'55'52'57'4f'4c'46ull;  // "FLOWRUN2"
constexpr std::uint64_t kRunnerMagicFormat1 = 0x31'4e'55'52'57'4f'4c'46ull;  // "FLOWRUN1"
}  // namespace

std::string eta_text(double s) {
  char buf[64];
  if (!std::isfinite(s)) return "?";
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::fmod(s, 60));
  else std::snprintf(buf, sizeof buf, "%.1fh", s / 3600);
  return buf;
}

SceneRunner::SceneRunner(const Scene& scene) : scene_(scene), recorder_(scene) {
  const auto t0 = Clock::now();
  auto texture = make_texture(scene_);
  InitialState init = make_initial_state(scene_, texture);
  initial_ = init.particles;
  achieved_fraction_ = init.achieved_fraction;
  initial_overlap_ = init.max_overlap_ratio;
  engine_ = make_engine(scene_, std::move(init.particles), std::move(texture));
  min_dt_ = max_dt_ = scene_.time.dt;
  setup_ = seconds_since(t0);
}

SceneRunner::SceneRunner(const Scene& scene, const std::vector<std::uint8_t>& blob)
    : scene_(scene), recorder_(scene) {
  const auto t0 = Clock::now();
  std::istringstream in(std::string(blob.begin(), blob.end()));
  std::uint64_t magic = 0;
  in.read(reinterpret_cast<char*>(&magic), sizeof magic);
  if (in && magic == kRunnerMagicFormat1)
    throw std::runtime_error("run checkpoint format 1 (written before radial profiles and contact-onset "
                             "counting) is not read by this pipeflow version");
  if (in && magic == kRunnerMagicFormat2)
    throw std::runtime_error("run checkpoint format 2 (written before the adaptive time step) is not read "
                             "by this pipeflow version");
  if (!in || magic != kRunnerMagic) throw std::runtime_error("not a pipeflow run checkpoint");
  for (double* d : {&stepping_, &max_overlap_, &achieved_fraction_, &initial_overlap_, &max_approach_, &min_dt_,
                    &max_dt_})
    in.read(reinterpret_cast<char*>(d), sizeof *d);
  recorder_.load(in);
  engine_ = restore_engine(scene_, in);
  setup_ = seconds_since(t0);
  check_stop();
}

std::vector<std::uint8_t> SceneRunner::checkpoint() const {
  std::ostringstream out;
  out.write(reinterpret_cast<const char*>(&kRunnerMagic), sizeof kRunnerMagic);
  for (const double* d : {&stepping_, &max_overlap_, &achieved_fraction_, &initial_overlap_, &max_approach_,
                          &min_dt_, &max_dt_})
    out.write(reinterpret_cast<const char*>(d), sizeof *d);
  recorder_.save(out);
  engine_->save(out);
  const std::string s = out.str();
  return {s.begin(), s.end()};
}

double overlap_limit_ratio(const Scene& scene, double v) {
  const double speed = std::max(v, scene.velocity_scale());
  return kOverlapGuardHertzMultiple * hertz_overlap_ratio_per_speed(scene) * std::pow(speed, 0.8);
}

double SceneRunner::progress() const {
  if (scene_.time.dt_adaptive) return engine_->time() / scene_.time.duration;
  return static_cast<double>(engine_->step_count()) / static_cast<double>(scene_.total_steps());
}

std::int64_t SceneRunner::interval_count() const {
  return std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(scene_.time.duration / scene_.time.sample_interval - 1e-9)));
}

double SceneRunner::interval_length(std::int64_t j) const {
  const double si = scene_.time.sample_interval;
  return j + 1 < interval_count() ? si : scene_.time.duration - static_cast<double>(j) * si;
}

std::int64_t SceneRunner::interval_end_step() const {
  // The interval's step is its length / a whole number of steps (Scene::auto_time_step_at).
  const double length = interval_length(static_cast<std::int64_t>(recorder_.samples.size()));
  return engine_->clock_step() + std::max<std::int64_t>(1, std::llround(length / engine_->dt()));
}

void SceneRunner::start_next_interval(double approach_speed) {
  // "dt": "adaptive" (docs/physics.md): the auto rule at the design speed
  // v = max(v_s, kAdaptiveSpeedMargin * fastest approach of the interval just ended), for the
  // next interval's length; the clock is set to the interval's start j * sample_interval.
  const auto j = static_cast<std::int64_t>(recorder_.samples.size());
  if (j >= interval_count()) return;
  const double length = interval_length(j);
  const double v = std::max(scene_.velocity_scale(), kAdaptiveSpeedMargin * approach_speed);
  // A last interval shorter than one step of the rule is one step of its own length.
  const double dt = std::min(scene_.auto_time_step_at(v, length), length);
  engine_->set_time_step(dt, static_cast<double>(j) * scene_.time.sample_interval);
  min_dt_ = std::min(min_dt_, dt);
  max_dt_ = std::max(max_dt_, dt);
}

std::string overlap_problem(const Scene& scene, double overlap, double v) {
  char msg[512];
  if (!(overlap <= kOverlapModelLimit)) {
    std::snprintf(msg, sizeof msg,
                  "overlap reached %.3g of a diameter, beyond the contact model's range (%.2g): the grains are "
                  "too soft for these impact speeds (fastest approach %.3g m/s)",
                  overlap, kOverlapModelLimit, v);
    return msg;
  }
  const double limit = overlap_limit_ratio(scene, v);
  if (!(overlap <= limit)) {
    // The adaptive step already follows the impacts of the interval before; what is left to the
    // user there is its floor speed (time.impact_speed) or a fixed step.
    const char* hint = scene.time.dt_adaptive
                           ? "raise time.impact_speed, the design speed the adaptive step never goes below, or set a "
                             "smaller fixed dt"
                           : "try \"dt\": \"adaptive\" or a smaller dt";
    std::snprintf(msg, sizeof msg,
                  "overlap reached %.3g of a diameter, more than %.2g x the elastic Hertz overlap at the "
                  "fastest approach speed %.3g m/s (limit %.3g of a diameter): the time step does not resolve "
                  "these contacts (%s)",
                  overlap, kOverlapGuardHertzMultiple, v, limit, hint);
    return msg;
  }
  return "";
}

void SceneRunner::check_overlap(double approach_speed) const {
  const Sample& last = recorder_.samples.back();
  std::string why = overlap_problem(scene_, last.max_overlap_ratio, approach_speed);
  if (why.empty() && !std::isfinite(last.mass_flux)) why = "the mass flux is not finite";
  if (why.empty()) return;
  char where[128];
  std::snprintf(where, sizeof where, " (at t = %.6g s with dt = %.3g s)", engine_->time(), engine_->dt());
  throw std::runtime_error("simulation left its valid range: " + why + where);
}

bool SceneRunner::advance(std::int64_t max_steps) {
  if (finished()) return false;
  const std::int64_t now = engine_->step_count();
  std::int64_t end = 0;  // the step at which the current sample interval ends
  if (scene_.time.dt_adaptive) {
    end = interval_end_step();
  } else {
    const std::int64_t total = scene_.total_steps(), every = scene_.sample_every_steps();
    end = std::min(total, (now / every + 1) * every);
  }
  std::int64_t target = end;
  if (max_steps < target - now) target = now + std::max<std::int64_t>(1, max_steps);
  const auto t0 = Clock::now();
  engine_->advance(target - now);
  stepping_ += seconds_since(t0);
  if (engine_->step_count() == end) {
    const double approach = engine_->interval_max_approach_speed();  // record() resets it
    recorder_.record(*engine_);
    max_overlap_ = std::max(max_overlap_, recorder_.samples.back().max_overlap_ratio);
    max_approach_ = std::max(max_approach_, approach);
    check_overlap(approach);
    if (scene_.time.dt_adaptive) start_next_interval(approach);
    check_stop();
  }
  return !finished();
}

void SceneRunner::check_stop() {
  if (recorder_.samples.empty()) return;
  const Sample& last = recorder_.samples.back();
  const bool at_end = scene_.time.dt_adaptive
                          ? static_cast<std::int64_t>(recorder_.samples.size()) >= interval_count()
                          : engine_->step_count() >= scene_.total_steps();
  if (at_end) {
    stop_reason_ = "duration";
    return;
  }
  if (scene_.stop.jam_time > 0 && last.time >= scene_.stop.jam_time) {
    // Jammed: |q| <= jam_flux at every sample of the last jam_time seconds.
    bool jammed = true;
    for (auto it = recorder_.samples.rbegin(); it != recorder_.samples.rend(); ++it) {
      if (it->time < last.time - scene_.stop.jam_time - 1e-12) break;
      if (std::fabs(it->mass_flux) > scene_.stop.jam_flux) {
        jammed = false;
        break;
      }
    }
    if (jammed) {
      stop_reason_ = "jammed";
      return;
    }
  }
  if (scene_.stop.flux_stderr > 0 && last.time >= scene_.time.transient) {
    std::vector<double> window;
    for (const auto& x : recorder_.samples)
      if (x.time >= scene_.time.transient - 1e-12) window.push_back(x.mass_flux);
    // At least 10 batches of 10 samples, tested every 10 samples: short batches would
    // underestimate the standard error of a correlated flux.
    if (window.size() >= 100 && window.size() % 10 == 0) {
      const MeanEstimate m = batch_means(window);
      if (m.batches >= 10 && m.stderr_ <= scene_.stop.flux_stderr) stop_reason_ = "converged";
    }
  }
}

RunSummary SceneRunner::summary() const {
  RunSummary s;
  s.particles = particles();
  s.texture_spheres = static_cast<std::int64_t>(engine_->texture().size());
  s.steps = engine_->step_count();
  s.sim_time = engine_->time();
  s.dt = min_dt_;
  s.dt_max = max_dt_;
  s.max_approach_speed = max_approach_;
  s.wall_seconds = stepping_;
  s.setup_seconds = setup_;
  s.particle_steps_per_second =
      stepping_ > 0 ? static_cast<double>(s.steps) * static_cast<double>(s.particles) / stepping_ : 0;
  for (double m : engine_->particles().mass) s.total_mass += m;
  std::vector<double> window;
  for (const auto& x : recorder_.samples)
    if (x.time >= scene_.time.transient - 1e-12) window.push_back(x.mass_flux);
  s.mass_flux = batch_means(window);
  s.mass_flux_final = recorder_.samples.empty() ? mass_flux(*engine_) : recorder_.samples.back().mass_flux;
  s.max_overlap_ratio = max_overlap_;
  s.achieved_volume_fraction = achieved_fraction_;
  s.initial_max_overlap_ratio = initial_overlap_;
  s.dissipation_a_n = engine_->dissipation();
  s.neighbor_builds = engine_->neighbor_builds();
  s.neighbor_skin = engine_->neighbor_skin();
  s.engine_variant = engine_->variant().describe();
  s.engine_simd = to_string(engine_->simd());
  s.engine_threads = engine_->threads_used();
  s.stop_reason = stop_reason_.empty() ? "running" : stop_reason_;
  return s;
}

RunOutcome run_scene(const Scene& scene, const RunHooks& hooks) {
  SceneRunner runner(scene);
  runner.set_threads(hooks.threads);
  auto last_report = Clock::now();
  std::int64_t next_hook = 0;
  auto maybe_hook = [&]() {
    if (hooks.every_steps > 0 && hooks.on_every && runner.engine().step_count() == next_hook) {
      hooks.on_every(runner.engine());
      next_hook += hooks.every_steps;
    }
  };
  maybe_hook();
  while (true) {
    const std::int64_t room = hooks.every_steps > 0 ? next_hook - runner.engine().step_count() : INT64_MAX;
    const bool more = runner.advance(room);
    maybe_hook();
    if (hooks.progress_seconds > 0 && seconds_since(last_report) > hooks.progress_seconds) {
      last_report = Clock::now();
      const double frac = runner.progress();
      const double rate = static_cast<double>(runner.engine().step_count()) *
                          static_cast<double>(runner.particles()) / runner.stepping_seconds();
      std::fprintf(stderr, "pipeflow: t = %.4g / %.4g s (%.1f%%), %.3g particle-steps/s, ETA %s\n",
                   runner.engine().time(), scene.time.duration, 100 * frac, rate,
                   eta_text(runner.stepping_seconds() / frac * (1 - frac)).c_str());
    }
    if (!more || (hooks.stop && hooks.stop())) break;
  }
  if (hooks.on_end) hooks.on_end(runner);
  return RunOutcome{runner.summary(), runner.recorder(), runner.texture(), runner.initial()};
}

Json summary_to_json(const RunSummary& s) {
  return Json{{"particles", s.particles},
              {"texture_spheres", s.texture_spheres},
              {"steps", s.steps},
              {"sim_time", s.sim_time},
              {"dt", s.dt},
              {"dt_max", s.dt_max},
              {"max_approach_speed", s.max_approach_speed},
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
              {"neighbor_skin", s.neighbor_skin},
              {"engine_variant", s.engine_variant},
              {"engine_simd", s.engine_simd},
              {"engine_threads", s.engine_threads},
              {"stop_reason", s.stop_reason}};
}

}  // namespace pipeflow
