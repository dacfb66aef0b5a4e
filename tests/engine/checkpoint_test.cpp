// Checkpoint / restore is bit-exact: an interrupted run ends identical to an uninterrupted one.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/texture.hpp"

#include "test_support.hpp"

using namespace pipeflow;

namespace {
auto fresh(const Scene& s, EngineChoice c = EngineChoice::Specialized) { return test_support::fresh_engine(s, c); }
void expect_identical(const Particles& a, const Particles& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.x == b.x);  // bit for bit (Vec3Array ==)
  EXPECT_TRUE(a.v == b.v);
  EXPECT_TRUE(a.omega == b.omega);
  EXPECT_EQ(a.id, b.id);
}
}  // namespace

TEST(Checkpoint, RestoredRunIsBitIdentical) {
  const Scene s = scene_from_json(Json::parse(
      R"({"volume_fraction":0.3,"initial":{"radial_speed":0.2},"pipe":{"length":0.08,"texture":{"kind":"helix","pitch":0.02}},
          "species":[{"diameter":0.0024,"volume_share":0.6},{"diameter":0.0016,"volume_share":0.4}]})"));
  auto a = fresh(s);
  a->advance(3000);
  std::stringstream ckpt;
  a->save(ckpt);
  a->advance(4000);

  auto b = fresh(s);  // a new process would build the engine from the scene, then restore
  b->restore(ckpt);
  EXPECT_EQ(b->step_count(), 3000);
  b->advance(4000);
  expect_identical(a->particles(), b->particles());
  EXPECT_GT(a->neighbor_builds(), 2);  // the window crossed neighbour rebuilds
}

// The skin the rate rule chose and the step of the last build travel in the checkpoint: the
// resumed run chooses the same skins at the same builds (engine/neighbors.hpp, SkinRule).
TEST(Checkpoint, ResumedRunChoosesTheSameSkins) {
  const Scene s = scene_from_json(Json::parse(
      R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"initial":{"radial_speed":0.3},"pipe":{"length":0.04}})"));
  auto a = fresh(s);
  const double first = a->neighbor_skin();
  a->advance(2500);
  const std::int64_t builds = a->neighbor_builds();
  const double chosen = a->neighbor_skin();
  ASSERT_GE(builds, 3);          // the rule has acted more than once ...
  ASSERT_NE(chosen, first);      // ... and moved the skin off the first build's
  std::stringstream ckpt;
  a->save(ckpt);
  a->advance(2500);
  auto b = restore_engine(s, ckpt);
  EXPECT_EQ(b->neighbor_skin(), chosen);
  b->advance(2500);
  EXPECT_GT(a->neighbor_builds(), builds);  // the second half rebuilt, with skins chosen after the resume
  test_support::expect_same_grains(*a, *b, "resumed after the skin changed");
  EXPECT_EQ(a->neighbor_skin(), b->neighbor_skin());
}

TEST(Checkpoint, SameSeedIsBitIdentical) {
  const Scene s = scene_from_json(Json::parse(R"({"volume_fraction":0.3,"pipe":{"length":0.08}})"));
  auto a = fresh(s), b = fresh(s);
  a->advance(5000);
  b->advance(5000);
  expect_identical(a->particles(), b->particles());
}

TEST(Checkpoint, GarbageIsRejected) {
  const Scene s = scene_from_json(Json::parse(R"({"pipe":{"length":0.05}})"));
  auto a = fresh(s);
  std::stringstream junk("definitely not a checkpoint");
  EXPECT_THROW(a->restore(junk), std::runtime_error);
}
