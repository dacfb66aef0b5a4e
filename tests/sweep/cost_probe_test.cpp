// The short copy of a probed pipe (sweep/cost_probe.hpp): the later-cost factor of `plan` is
// measured on it, so it must be the same scene in all but its length (and a random texture's
// count, which scales with the length), hold about the grains asked for, and stay a valid scene:
// a whole number of helix or ring pitches, at least 4 diameters of the largest sphere.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/scene.hpp"
#include "sweep/cost_probe.hpp"

namespace pipeflow {
namespace {

double grains(const Scene& s) {
  double n = 0;
  for (auto k : s.grain_counts()) n += static_cast<double>(k);
  return n;
}

Scene scene(const char* json) { return scene_from_json(Json::parse(json)); }

TEST(ShortPipe, PlainPipeCutToAboutTheGrainsAsked) {
  const Scene s = scene(R"({"pipe": {"length": 1.0, "aspect_ratio": 8}, "volume_fraction": 0.4})");
  Scene cut;
  ASSERT_TRUE(short_pipe(s, 1000, cut));
  // Grain counts are rounded per species, so the cut holds 1000 grains to within one.
  EXPECT_NEAR(grains(cut), 1000, 1.0);
  EXPECT_NEAR(cut.pipe.length, s.pipe.length * 1000 / grains(s), 1e-3 * cut.pipe.length);
  EXPECT_EQ(cut.pipe.aspect_ratio, s.pipe.aspect_ratio);
  EXPECT_EQ(cut.volume_fraction, s.volume_fraction);
  EXPECT_EQ(cut.time.dt, s.time.dt);
  EXPECT_EQ(cut.time.duration, s.time.duration);
}

TEST(ShortPipe, HelixPipeKeepsAWholeNumberOfPitches) {
  const Scene s = scene(R"({"pipe": {"length": 1.0, "aspect_ratio": 5, "texture": {"kind": "helix", "pitch": 0.05}},
                           "volume_fraction": 0.2})");
  Scene cut;
  ASSERT_TRUE(short_pipe(s, 1000, cut));
  const double turns = cut.pipe.length / 0.05;
  EXPECT_NEAR(turns, std::round(turns), 1e-9);
  // Rounded up to whole pitches: at least the grains asked for, fewer than one pitch more.
  const double per_pitch = grains(s) / 20;
  EXPECT_GE(grains(cut), 1000 - 1);
  EXPECT_LT(grains(cut), 1000 + per_pitch + 1);
}

TEST(ShortPipe, RandomTextureCountScalesWithTheLength) {
  const Scene s = scene(R"({"pipe": {"length": 1.0, "aspect_ratio": 5, "texture": {"kind": "random", "count": 2000}},
                           "volume_fraction": 0.2})");
  Scene cut;
  ASSERT_TRUE(short_pipe(s, 1000, cut));
  EXPECT_EQ(cut.pipe.texture.count, std::llround(2000 * cut.pipe.length / s.pipe.length));
}

TEST(ShortPipe, NoCutWhereTheSceneIsAlreadySmallOrTheCutInvalid) {
  Scene cut;
  // About 1560 grains: not more than 1.5 x 1000, so the scene itself is the short run.
  EXPECT_FALSE(short_pipe(scene(R"({"pipe": {"length": 0.1, "aspect_ratio": 5}, "volume_fraction": 0.2})"), 1000, cut));
  // A 1 m helix pitch in a 1 m pipe: one pitch is the whole pipe, no shorter periodic cut.
  EXPECT_FALSE(short_pipe(scene(R"({"pipe": {"length": 1.0, "aspect_ratio": 5, "texture": {"kind": "helix", "pitch": 1.0}},
                                   "volume_fraction": 0.2})"), 10, cut));
}

}  // namespace
}  // namespace pipeflow
