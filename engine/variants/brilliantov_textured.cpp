// The four Simulation variants (friction x species) of BrilliantovLaw with a textured wall
// (engine/simulation_factory.hpp says why each (law, texture) pair has its own file).
#include "engine/contact/brilliantov.hpp"
#include "engine/simulation.hpp"

namespace pipeflow {
template std::unique_ptr<Engine> make_simulation<BrilliantovLaw, true>(const Scene&, Particles, std::vector<TextureSphere>,
                                                               double, SimdIsa, bool, bool);
}  // namespace pipeflow
