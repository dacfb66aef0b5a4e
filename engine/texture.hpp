// Wall textures: fixed spheres of the wall material whose centres lie on the wall surface
// (radius R from the axis), so they protrude by half their diameter into the pipe.
#pragma once
#include <vector>

#include "engine/particles.hpp"
#include "engine/scene.hpp"

namespace pipeflow {

/// Generates the texture of a scene (empty for "none"). Helix: per start, N = round(arc / d_g)
/// spheres evenly spaced along the helix arc over L; rings: one every pitch, floor(2 pi R / d_g)
/// evenly spaced per ring; random: non-overlapping uniform wall positions (count or coverage).
/// Throws InputError when a random texture cannot be placed.
std::vector<TextureSphere> make_texture(const Scene& s);

}  // namespace pipeflow
