// Running one scene from start to end: texture, initial state, engine, sampling, early stop,
// checkpoints and the summary. Used by `pipeflow simulate` and by the campaign scheduler.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "analysis/batch_means.hpp"
#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/observers.hpp"

namespace pipeflow {

struct RunSummary {
  std::int64_t particles = 0;
  std::int64_t texture_spheres = 0;
  std::int64_t steps = 0;
  double sim_time = 0;            ///< [s]
  double dt = 0;                  ///< time step used [s] (resolved when the scene says "auto"; the
                                  ///< smallest step of the run when it says "adaptive")
  double dt_max = 0;              ///< the largest step of the run [s] (= dt unless "adaptive")
  double max_approach_speed = 0;  ///< fastest approach speed of any contact over the run [m/s]
  double wall_seconds = 0;        ///< stepping only [s], summed over resumes
  double setup_seconds = 0;       ///< initial placement and engine construction [s]
  double particle_steps_per_second = 0;
  double total_mass = 0;          ///< [kg]
  MeanEstimate mass_flux;         ///< over [transient, end] [kg/s]
  double mass_flux_final = 0;     ///< [kg/s]
  double max_overlap_ratio = 0;   ///< over the whole run
  double achieved_volume_fraction = 0;
  double initial_max_overlap_ratio = 0;
  double dissipation_a_n = 0;     ///< Brilliantov A_n [s] (0 for liggghts-hertz)
  std::int64_t neighbor_builds = 0;
  double neighbor_skin = 0;       ///< the skin of the last list build [m] (chosen by SkinRule)
  std::string engine_variant;
  std::string engine_simd;        ///< SIMD set of the grain loops (same bits at every choice)
  int engine_threads = 1;         ///< threads the steps ran on (same bits at every count)
  std::string stop_reason;        ///< "duration", "converged" or "jammed"
};

/// The overlap guard: a run is stopped when the largest overlap of a sample interval exceeds this
/// multiple of the elastic Hertz overlap at the interval's fastest approach speed (never taken
/// below the scene's velocity scale), for the contact type with the largest such overlap
/// (hertz_overlap_ratio_per_speed). Damping only shortens a compression, so a resolved two-body
/// impact stays below 1x; the margin covers a grain pressed by a few others at once.
inline constexpr double kOverlapGuardHertzMultiple = 3.0;

/// The guard's limit on overlap / diameter for a scene at approach speed v [m/s].
double overlap_limit_ratio(const Scene& scene, double v);
/// The contact model's own range: Hertz theory assumes a contact radius a = sqrt(R_eff xi) small
/// against the radius; at xi = 0.3 d (equal pair) a = 0.55 r. Beyond it a run is stopped whatever
/// the approach speed: the grains are too soft for these impacts.
inline constexpr double kOverlapModelLimit = 0.3;
/// Why an interval's largest overlap (per diameter) at approach speed v [m/s] puts the run out of
/// its valid range (one sentence, for the error message), or "" when it does not.
std::string overlap_problem(const Scene& scene, double overlap_ratio, double v);

/// One run, advanced sample by sample, so that callers can checkpoint, report and stop it.
class SceneRunner {
 public:
  /// A fresh run (builds the texture and the initial state).
  explicit SceneRunner(const Scene& scene);
  /// Continues a run from a checkpoint() blob; ends bit-identical to an uninterrupted run.
  SceneRunner(const Scene& scene, const std::vector<std::uint8_t>& checkpoint);

  /// Advances to the next sample (or to `max_steps` more steps, whichever is first) and records it;
  /// returns false once the run has finished (duration reached or an early-stop criterion met).
  bool advance(std::int64_t max_steps = INT64_MAX);
  bool finished() const { return !stop_reason_.empty(); }
  double progress() const;
  std::int64_t particles() const { return static_cast<std::int64_t>(engine_->particles().size()); }
  const Engine& engine() const { return *engine_; }
  const Recorder& recorder() const { return recorder_; }
  const std::vector<TextureSphere>& texture() const { return engine_->texture(); }
  /// The run's initial state (fresh runs only; empty after a resume).
  const Particles& initial() const { return initial_; }
  double stepping_seconds() const { return stepping_; }
  /// Threads inside the run from the next advance() on (Engine::set_threads; the same bits).
  void set_threads(int threads) { engine_->set_threads(threads); }

  std::vector<std::uint8_t> checkpoint() const;
  RunSummary summary() const;

 private:
  void check_stop();
  /// Adaptive step: the step at which the current sample interval ends, the number of sample
  /// intervals of the run, and the step of the next interval from the last one's approach speed.
  std::int64_t interval_end_step() const;
  std::int64_t interval_count() const;
  double interval_length(std::int64_t j) const;  ///< sample_interval, or what is left of the duration
  void start_next_interval(double approach_speed);
  void check_overlap(double approach_speed) const;
  Scene scene_;
  std::unique_ptr<Engine> engine_;
  Recorder recorder_;
  Particles initial_;
  double stepping_ = 0, setup_ = 0, max_overlap_ = 0, max_approach_ = 0, min_dt_ = 0, max_dt_ = 0;
  double achieved_fraction_ = 0, initial_overlap_ = 0;
  std::string stop_reason_;
};

struct RunHooks {
  /// Called every `every_steps` steps (0: never) - e.g. for VTK snapshots.
  std::int64_t every_steps = 0;
  std::function<void(const Engine&)> on_every;
  /// Progress reports on stderr about every this many wall seconds (0: silent).
  double progress_seconds = 0;
  /// Threads inside the run (Engine::set_threads), on the calling TBB arena.
  int threads = 1;
  /// Asked after every advance: true stops the run there (the Python module's Ctrl-C).
  std::function<bool()> stop;
  /// Called once with the runner when the run ends (the Python module stores results_of it).
  std::function<void(const SceneRunner&)> on_end;
};

struct RunOutcome {
  RunSummary summary;
  Recorder recorder;
  std::vector<TextureSphere> texture;
  Particles initial;
};

/// A whole run in one call (`pipeflow simulate`).
RunOutcome run_scene(const Scene& scene, const RunHooks& hooks = {});

Json summary_to_json(const RunSummary& s);

/// "2m05s"-style duration for progress lines.
std::string eta_text(double seconds);

}  // namespace pipeflow
