// Scenes and initial states shared by the benchmark programs (built once per size and cached).
#pragma once
#include <vector>

#include "engine/particles.hpp"
#include "engine/scene.hpp"

namespace pipeflow::bench {

/// Plain pipe, D/d = 5, phi = 0.2, liggghts-hertz, dt = 5e-7 s (the scene A of
/// docs/performance.md: 3125 grains per metre), with the length chosen for about `grains` grains.
/// helix: the 50 mm helix texture of scene B instead (the length must then be a multiple of 0.05 m).
Scene plain_scene(long grains, double friction = 0.5, bool helix = false);

/// The initial state of a scene (cached by grain count, friction and texture: placement of 1e5
/// grains takes seconds).
const Particles& initial_state(const Scene& s);
const std::vector<TextureSphere>& texture_of(const Scene& s);

}  // namespace pipeflow::bench
