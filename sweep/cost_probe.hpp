// What a campaign's runs cost on this machine, measured before they run (`plan`).
//
// A constant throughput cannot be right for every scene: contacts per grain, texture spheres,
// species and threads change the cost per grain-step (docs/performance.md, "Against LIGGGHTS").
// The probe therefore runs a few of the campaign's own scenes for a moment: for each, it builds the
// run (texture, initial state, engine: the setup a real run pays once) and steps it for about
// `seconds_per_scene` of wall time, and measures setup seconds and particle-steps per second. Which
// scenes: the runs sorted by their work (grains x steps), up to `scenes` of them evenly spaced in
// that order, the largest always among them, so that the runs that dominate the wall time are
// measured. Every other run takes the rate of the probed run nearest in work. The probe writes
// nothing; it costs about scenes x (setup + seconds_per_scene).
#pragma once
#include <vector>

#include "sweep/spec.hpp"

namespace pipeflow {

struct ProbedRun {
  std::size_t run = 0;           ///< index into Campaign::runs
  double setup_seconds = 0;      ///< texture, initial state and engine [s]
  double steps_per_second = 0;   ///< particle-steps per second of its first steps
};

struct RunCost {
  double work = 0;     ///< particle-steps of the whole run (grains x planned steps)
  double seconds = 0;  ///< setup + work / the rate of the nearest probed run [s], on one core
};

struct CostProbe {
  std::vector<ProbedRun> probed;
  std::vector<RunCost> runs;  ///< one per Campaign::runs
};

CostProbe probe_cost(const Campaign& c, int scenes = 4, double seconds_per_scene = 0.25);

/// Wall time of the campaign's runs on `cores` cores as the scheduler shares them: one run per
/// core while runs wait, then the spare cores go to the running runs, which use them from
/// parallel_min_grains() grains on (engine/engine.hpp). So the cores stay busy, and the wall
/// time is the total over the cores unless one run alone is longer than that: a run too small to
/// share its steps takes its one-core time, a larger one its time over the cores.
double campaign_seconds(const Campaign& c, const CostProbe& p, unsigned cores);

}  // namespace pipeflow
