// Helpers shared by the engine tests.
#pragma once
#include <memory>

#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/texture.hpp"

namespace pipeflow::test_support {

/// An engine for a scene, from its texture and initial state, as a run builds it.
inline std::unique_ptr<Engine> fresh_engine(const Scene& s, EngineChoice c = EngineChoice::Specialized) {
  auto tex = make_texture(s);
  auto init = make_initial_state(s, tex);
  return make_engine(s, std::move(init.particles), std::move(tex), c);
}

}  // namespace pipeflow::test_support
