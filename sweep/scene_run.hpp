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
  double dt = 0;                  ///< time step used [s] (resolved when the scene says "auto")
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
  std::string engine_variant;
  std::string stop_reason;        ///< "duration", "converged" or "jammed"
};

/// A run whose overlap exceeds this fraction of a diameter has diverged and is stopped.
inline constexpr double kMaxOverlapRatio = 0.1;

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

  std::vector<std::uint8_t> checkpoint() const;
  RunSummary summary() const;

 private:
  void check_stop();
  Scene scene_;
  std::unique_ptr<Engine> engine_;
  Recorder recorder_;
  Particles initial_;
  double stepping_ = 0, setup_ = 0, max_overlap_ = 0;
  double achieved_fraction_ = 0, initial_overlap_ = 0;
  std::string stop_reason_;
};

struct RunHooks {
  /// Called every `every_steps` steps (0: never) - e.g. for VTK snapshots.
  std::int64_t every_steps = 0;
  std::function<void(const Engine&)> on_every;
  /// Progress reports on stderr about every this many wall seconds (0: silent).
  double progress_seconds = 0;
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
