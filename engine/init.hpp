// The paper's initial state: grains uniformly random along the whole pipe without overlaps,
// radial velocity components uniform in [-v_t, v_t], v_z = 0, no spin.
#pragma once
#include <vector>

#include "engine/particles.hpp"
#include "engine/scene.hpp"

namespace pipeflow {

struct InitialState {
  Particles particles;
  double achieved_fraction = 0;   ///< sum of grain volumes / smooth pipe volume
  double max_overlap_ratio = 0;   ///< largest remaining overlap / smaller diameter
  int relaxation_sweeps = 0;
};

/// Random placement followed by overlap relaxation (random sequential addition stalls near
/// phi = 0.3 in narrow pipes; relaxation reaches phi = 0.5 at D/d >= 5 and 0.45 at D/d = 3).
/// Throws InputError naming volume_fraction when the fraction cannot be reached.
InitialState make_initial_state(const Scene& s, const std::vector<TextureSphere>& texture);

/// Largest overlap accepted at the start, relative to the smaller diameter of the pair.
inline constexpr double kInitialOverlapTolerance = 1e-4;

}  // namespace pipeflow
