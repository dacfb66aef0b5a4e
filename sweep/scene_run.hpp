// Running one scene from start to end: texture, initial state, engine, sampling, summary.
// Used by `pipeflow simulate` (and by the campaign scheduler once it exists).
#pragma once
#include <functional>
#include <memory>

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
  double wall_seconds = 0;        ///< stepping only [s]
  double setup_seconds = 0;       ///< initial placement and engine construction [s]
  double particle_steps_per_second = 0;
  double total_mass = 0;          ///< [kg]
  MeanEstimate mass_flux;         ///< over [transient, duration] [kg/s]
  double mass_flux_final = 0;     ///< [kg/s]
  double max_overlap_ratio = 0;   ///< over the whole run
  double achieved_volume_fraction = 0;
  double initial_max_overlap_ratio = 0;
  double dissipation_a_n = 0;     ///< Brilliantov A_n [s] (0 for liggghts-hertz)
  std::int64_t neighbor_builds = 0;
  std::string engine_variant;
};

struct RunHooks {
  /// Called after every sample with the engine and the recorder.
  std::function<void(const Engine&, const Recorder&)> on_sample;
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

RunOutcome run_scene(const Scene& scene, const RunHooks& hooks = {});

Json summary_to_json(const RunSummary& s);

}  // namespace pipeflow
