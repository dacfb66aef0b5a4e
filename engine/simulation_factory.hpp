// Construction of the concrete Simulation<Law, Features> for a scene, split by (law, texture):
// each pair's four variants (friction x species) are instantiated in their own file under
// engine/variants/, so a build compiles the 16 step loops on several cores instead of one file.
#pragma once
#include <memory>
#include <vector>

#include "engine/engine.hpp"

namespace pipeflow {

/// Features<Texture, friction, poly> with contact law Law, stepping with the instruction set isa.
/// Defined in engine/simulation.hpp, instantiated in engine/variants/<law>_<texture>.cpp.
template <class Law, bool Texture>
std::unique_ptr<Engine> make_simulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture,
                                        double a_n, SimdIsa isa, bool friction, bool poly);

struct BrilliantovLaw;
struct LiggghtsHertzLaw;
extern template std::unique_ptr<Engine> make_simulation<BrilliantovLaw, false>(
    const Scene&, Particles, std::vector<TextureSphere>, double, SimdIsa, bool, bool);
extern template std::unique_ptr<Engine> make_simulation<BrilliantovLaw, true>(
    const Scene&, Particles, std::vector<TextureSphere>, double, SimdIsa, bool, bool);
extern template std::unique_ptr<Engine> make_simulation<LiggghtsHertzLaw, false>(
    const Scene&, Particles, std::vector<TextureSphere>, double, SimdIsa, bool, bool);
extern template std::unique_ptr<Engine> make_simulation<LiggghtsHertzLaw, true>(
    const Scene&, Particles, std::vector<TextureSphere>, double, SimdIsa, bool, bool);

}  // namespace pipeflow
