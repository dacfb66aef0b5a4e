// Helpers shared by the engine tests.
#pragma once
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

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

/// Two engines hold the same grains bit for bit: state, ids, wall flags and histories, list
/// builds, the skin and contact onsets (`at` names the comparison in a failure).
inline void expect_same_grains(const Engine& a, const Engine& b, const std::string& at) {
  const Particles &p = a.particles(), &q = b.particles();
  EXPECT_TRUE(p.x == q.x && p.v == q.v && p.omega == q.omega && p.f == q.f && p.tau == q.tau) << at;
  EXPECT_EQ(p.id, q.id) << at;
  EXPECT_EQ(p.wall_touch, q.wall_touch) << at;
  EXPECT_EQ(0, std::memcmp(p.wall_spring.data(), q.wall_spring.data(), p.size() * sizeof(Vec3))) << at;
  EXPECT_EQ(a.neighbor_builds(), b.neighbor_builds()) << at;
  EXPECT_EQ(a.neighbor_skin(), b.neighbor_skin()) << at;  // the same skins chosen (SkinRule)
  ASSERT_EQ(a.contact_onsets().size(), b.contact_onsets().size());
  for (std::size_t k = 0; k < a.contact_onsets().size(); ++k) {
    EXPECT_EQ(a.contact_onsets()[k].grain, b.contact_onsets()[k].grain) << at;
    EXPECT_EQ(a.contact_onsets()[k].wall, b.contact_onsets()[k].wall) << at;
    EXPECT_EQ(a.contact_onsets()[k].texture, b.contact_onsets()[k].texture) << at;
  }
}

}  // namespace pipeflow::test_support
