// What a campaign's runs cost on this machine, measured before they run (`plan`).
//
// A constant throughput cannot be right for every scene: contacts per grain, texture spheres,
// species and threads change the cost per grain-step (docs/performance.md, "Against LIGGGHTS").
// The probe therefore runs a few of the campaign's own scenes for a moment: for each, it builds the
// run (texture, initial state, engine: the setup a real run pays once) and steps it for about
// `seconds_per_scene` of processor time, and measures setup seconds and particle-steps per second
// (in processor time: the estimate is that of cores the campaign has to itself). Which
// scenes: the runs sorted by their work (grains x steps), up to `scenes` of them evenly spaced in
// that order, the largest always among them, so that the runs that dominate the wall time are
// measured. Every other run takes the rate of the probed run nearest in work.
//
// Those first moments are not the whole run: a flow speeds up, collides more and rebuilds its
// neighbour lists more often as it develops, and an adaptive step shortens with it. So each probed
// scene is also run in a short copy of its pipe (the same scene with its length cut to about
// kShortPipeGrains grains, a whole number of texture periods), through its whole duration or
// `seconds_per_scene` x kShortPipeBudget of processor time: the short pipe's cost per simulated second
// over the run, against its cost over the same first moments the full probe timed, is the
// run's later-cost factor (1 where no short copy is valid). The probe writes nothing.
#pragma once
#include <vector>

#include "sweep/spec.hpp"

namespace pipeflow {

/// Grains of the short copy of a probed pipe: enough for its timing to stand above the timer's
/// noise over the full probe's first moments, few enough for its whole duration to take seconds.
inline constexpr double kShortPipeGrains = 1000;
/// Processor-time budget of the short copy, in units of the full probe's `seconds_per_scene`.
inline constexpr double kShortPipeBudget = 8;

struct ProbedRun {
  std::size_t run = 0;           ///< index into Campaign::runs
  double setup_seconds = 0;      ///< texture, initial state and engine [s of processor time]
  double steps_per_second = 0;   ///< particle-steps per processor second of its first steps
  /// The whole run's cost per simulated second over that of its first steps, from the short
  /// pipe [-]; 1 when no short copy was run.
  double later_cost_factor = 1;
};

struct RunCost {
  double work = 0;     ///< particle-steps of the whole run (grains x planned steps)
  double seconds = 0;  ///< setup + work / rate x later-cost factor of the nearest probed run [s], one core
};

struct CostProbe {
  std::vector<ProbedRun> probed;
  std::vector<RunCost> runs;  ///< one per Campaign::runs
};

CostProbe probe_cost(const Campaign& c, int scenes = 4, double seconds_per_scene = 0.25);

/// The scene with its pipe cut to about `grains` grains: the length scaled by grains / N, at least
/// the validity minimum, rounded up to a whole number of helix or ring pitches, a random texture's
/// sphere count scaled with the length. Returns false (and leaves `out` alone) where the scene is
/// already about that small or the cut pipe is not a valid scene.
bool short_pipe(const Scene& s, double grains, Scene& out);

/// Wall time of the campaign's runs on `cores` cores as the scheduler shares them: one run per
/// core while runs wait, then the spare cores go to the running runs, which use them from
/// parallel_min_grains() grains on (engine/engine.hpp). So the cores stay busy, and the wall
/// time is the total over the cores unless one run alone is longer than that: a run too small to
/// share its steps takes its one-core time, a larger one its time over the cores.
double campaign_seconds(const Campaign& c, const CostProbe& p, unsigned cores);

}  // namespace pipeflow
