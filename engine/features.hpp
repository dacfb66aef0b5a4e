// Features<Texture, Friction, Polydisperse>: what a scene uses, as compile-time switches of the
// step (engine/simulation.hpp). A feature the scene does not use is compiled out: the template
// is chosen once per run by make_engine(), never branched per pair.
#pragma once

namespace pipeflow {

template <bool Texture, bool Friction, bool Polydisperse>
struct Features {
  static constexpr bool texture = Texture;    ///< wall texture spheres present
  static constexpr bool friction = Friction;  ///< mu > 0: tangential force, torque, rotation
  static constexpr bool poly = Polydisperse;  ///< more than one species: per-pair parameters
};

}  // namespace pipeflow
