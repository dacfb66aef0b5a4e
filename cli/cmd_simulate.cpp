#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <iostream>

#include "engine/texture.hpp"
#include "cli/commands.hpp"
#include "cli/run_files.hpp"
#include "sweep/run_driver.hpp"
#include "sweep/scene_run.hpp"
#include "sweep/snapshot_series.hpp"

namespace pipeflow {

void add_simulate_command(CLI::App& app) {
  struct Opts {
    std::string scene, out;
    std::vector<std::string> set;
    bool json = false, quiet = false;
    std::int64_t vtk_every = 0;
    int threads = 1;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("simulate", "Run one scene and print its summary");
  cmd->add_option("scene", o->scene, "Scene file (JSON, SI units; see docs/scene.md)")->required();
  cmd->add_option("--set", o->set, "Override a scene key, e.g. --set volume_fraction=0.3");
  cmd->add_flag("--json", o->json, "Print the summary as JSON on stdout");
  cmd->add_option("--out", o->out, "Write time series, density maps and the scene to this folder");
  cmd->add_option("--vtk-every", o->vtk_every, "Write a ParaView snapshot every N steps into OUT/vtk (needs --out; default: the scene's output.vtk_every)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", o->quiet, "No progress lines on stderr");
  cmd->add_option("--threads", o->threads,
                  "Threads inside the run (default 1; 0: all cores). The same bits at every count; runs below " +
                      std::to_string(kParallelMinGrains) + " grains step serially")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([o]() {
    const Scene scene = load_scene(o->scene, o->set);
    if (o->vtk_every > 0 && o->out.empty())
      throw InputError({{"--vtk-every", std::to_string(o->vtk_every), "needs --out DIR for the snapshots"}});
    RunHooks hooks;
    hooks.progress_seconds = o->quiet ? 0 : SchedulerOptions{}.log_every;  // as often as a campaign's log lines
    SchedulerOptions threads;  // 0: every core, as `run --threads 0`
    threads.threads = o->threads;
    hooks.threads = engine_threads(threads);
    // Snapshots: --vtk-every, else the scene's output.vtk_every (written only with --out).
    const std::int64_t vtk_every = o->vtk_every > 0 ? o->vtk_every : scene.output.vtk_every;
    std::shared_ptr<SnapshotSeries> snapshots;
    if (vtk_every > 0 && !o->out.empty()) {
      snapshots = std::make_shared<SnapshotSeries>(o->out + "/vtk", vtk_every);
      hooks.every_steps = vtk_every;
      hooks.on_every = [snapshots](const Engine& e) { snapshots->maybe_write(e); };
    }
    // The run's threads: an arena of that many (TBB allows cores - 1 workers unless told more).
    tbb::global_control allow(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(hooks.threads));
    tbb::task_arena arena(hooks.threads);
    RunOutcome run = arena.execute([&] { return run_scene(scene, hooks); });
    if (!o->out.empty()) {
      write_run_files(o->out, scene, run);
    }
    const Json j = summary_to_json(run.summary);
    if (o->json) {
      std::cout << j.dump(2) << std::endl;
    } else {
      const auto& s = run.summary;
      std::printf("particles %lld (+%lld texture spheres), phi = %.4f, variant %s\n",
                  static_cast<long long>(s.particles), static_cast<long long>(s.texture_spheres),
                  s.achieved_volume_fraction, s.engine_variant.c_str());
      std::printf("%lld steps, %.4g s simulated in %.3g s (%.3g particle-steps/s, %d thread%s)\n",
                  static_cast<long long>(s.steps), s.sim_time, s.wall_seconds, s.particle_steps_per_second,
                  s.engine_threads, s.engine_threads == 1 ? "" : "s");
      std::printf("mass flux: mean %.6g +- %.2g kg/s over [%.3g, %.3g] s (%d batches), final %.6g kg/s\n",
                  s.mass_flux.mean, s.mass_flux.stderr_, scene.time.transient, scene.time.duration,
                  s.mass_flux.batches, s.mass_flux_final);
      std::printf("largest overlap %.3g of a diameter; total mass %.6g kg\n", s.max_overlap_ratio, s.total_mass);
      if (!o->out.empty()) std::printf("files written to %s\n", o->out.c_str());
    }
  });
}

}  // namespace pipeflow
