// The bulk-relative neighbour-rebuild criterion (untextured walls): the list is rebuilt less
// often when the whole column falls, and the trajectories are those of the general path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/neighbors.hpp"
#include "engine/reference_step.hpp"
#include "engine/texture.hpp"

#include "test_support.hpp"

using namespace pipeflow;

namespace {
Scene parse(const std::string& text) { return scene_from_json(Json::parse(text)); }

/// Largest distance between the grains of two engines (matched by id, periodic z) [m].
double worst_distance(const Particles& a, const Particles& b, double L) {
  std::vector<std::size_t> slot_b(b.size());
  for (std::size_t k = 0; k < b.size(); ++k) slot_b[b.id[k]] = k;
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    Vec3 d = a.x[k] - b.x[slot_b[a.id[k]]];
    d.z() -= L * std::round(d.z() / L);
    worst = std::max(worst, d.norm());
  }
  return worst;
}
/// The scene's initial grains with their axial velocity set to vz [m/s]: a falling column.
Particles falling_column(const Scene& s, const std::vector<TextureSphere>& tex, double vz) {
  Particles p = make_initial_state(s, tex).particles;
  for (std::size_t i = 0; i < p.size(); ++i) p.v[i].z() = vz;
  return p;
}
}  // namespace

TEST(RebuildCriterion, ChosenByTheWall) {
  auto plain = test_support::fresh_engine(parse(R"({"volume_fraction":0.2,"pipe":{"length":0.03}})"));
  EXPECT_EQ(plain->rebuild_criterion(), RebuildCriterion::BulkRelative);
  auto general = test_support::fresh_engine(parse(R"({"volume_fraction":0.2,"pipe":{"length":0.03}})"),
                                            EngineChoice::General);
  EXPECT_EQ(general->rebuild_criterion(), RebuildCriterion::BulkRelative);  // texture-capable, none here
  auto helix = test_support::fresh_engine(
      parse(R"({"volume_fraction":0.2,"pipe":{"length":0.04,"texture":{"kind":"helix","pitch":0.02}}})"));
  EXPECT_EQ(helix->rebuild_criterion(), RebuildCriterion::BulkRelativeTextured);
  EXPECT_THROW(helix->set_rebuild_criterion(RebuildCriterion::BulkRelative), std::invalid_argument);
  plain->set_rebuild_criterion(RebuildCriterion::Absolute);
  EXPECT_EQ(plain->rebuild_criterion(), RebuildCriterion::Absolute);
}

TEST(RebuildCriterion, UniformShiftNeedsNoRebuildButSpreadDoes) {
  const double skin = 2e-4, L = 0.1;
  RebuildCheck bulk, absolute;
  for (double dz : {-3e-3, -3.05e-3, -2.95e-3}) {  // the column fell 3 mm, spread 0.1 mm
    bulk.add<RebuildCriterion::BulkRelative>(Vec3(1e-5, -2e-5, dz));
    absolute.add<RebuildCriterion::Absolute>(Vec3(1e-5, -2e-5, dz));
  }
  EXPECT_FALSE(bulk.needed<RebuildCriterion::BulkRelative>(skin, L));
  EXPECT_TRUE(absolute.needed<RebuildCriterion::Absolute>(skin, L));
  bulk.add<RebuildCriterion::BulkRelative>(Vec3(0, 0, -3.25e-3));  // spread 0.3 mm > skin
  EXPECT_TRUE(bulk.needed<RebuildCriterion::BulkRelative>(skin, L));
  RebuildCheck radial;
  radial.add<RebuildCriterion::BulkRelative>(Vec3(1.1e-4, 0, 0));  // radial motion counts fully
  EXPECT_TRUE(radial.needed<RebuildCriterion::BulkRelative>(skin, L));
  RebuildCheck far;  // past a quarter period the minimum image would soon be ambiguous
  far.add<RebuildCriterion::BulkRelative>(Vec3(0, 0, -0.26 * L));
  EXPECT_TRUE(far.needed<RebuildCriterion::BulkRelative>(skin, L));
}

TEST(RebuildCriterion, TexturedWallsAllowTheFullSkinAgainstTheFixedSpheres) {
  const double skin = 2e-4, L = 0.1;
  // The column falls 0.9 skin together: no pair distance changed, no grain went a skin.
  RebuildCheck within, beyond, spread;
  for (double dz : {-1.8e-4, -1.81e-4, -1.79e-4}) within.add<RebuildCriterion::BulkRelativeTextured>(Vec3(0, 0, dz));
  EXPECT_FALSE(within.needed<RebuildCriterion::BulkRelativeTextured>(skin, L));
  // One grain went 1.05 skin (it may reach a texture sphere it did not list): rebuild.
  for (double dz : {-1.8e-4, -2.1e-4}) beyond.add<RebuildCriterion::BulkRelativeTextured>(Vec3(0, 0, dz));
  EXPECT_TRUE(beyond.needed<RebuildCriterion::BulkRelativeTextured>(skin, L));
  // Grain pairs as BulkRelative: radial moves within skin/2 pass, one beyond skin/2 rebuilds.
  spread.add<RebuildCriterion::BulkRelativeTextured>(Vec3(0.55e-4, 0, 0));
  spread.add<RebuildCriterion::BulkRelativeTextured>(Vec3(-0.55e-4, 0, 0));
  EXPECT_FALSE(spread.needed<RebuildCriterion::BulkRelativeTextured>(skin, L));  // |u| = 0.55e-4 < skin/2
  spread.add<RebuildCriterion::BulkRelativeTextured>(Vec3(1.05e-4, 0, 0));       // radial 1.05e-4 > skin/2
  EXPECT_TRUE(spread.needed<RebuildCriterion::BulkRelativeTextured>(skin, L));
}

// The textured criterion against the absolute one and the all-pairs reference on a helix pipe
// (tolerance 1e-9 m as above: rebuilds at other steps reorder the force sums).
TEST(RebuildCriterion, TexturedCriterionMatchesTheGeneralPathAndTheReference) {
  const Scene s = parse(R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"initial":{"radial_speed":0.3},
      "pipe":{"length":0.04,"texture":{"kind":"helix","pitch":0.02}}})");
  auto tex = make_texture(s);
  const Particles init = falling_column(s, tex, -1.0);
  auto textured = make_engine(s, init, tex);
  auto general = make_engine(s, init, tex, EngineChoice::General);
  general->set_rebuild_criterion(RebuildCriterion::Absolute);
  textured->set_skin_rule(SkinRule{});  // one fixed skin: the build counts compare the criteria
  general->set_skin_rule(SkinRule{});
  ReferenceSimulation ref(s, init, tex);
  ASSERT_EQ(textured->rebuild_criterion(), RebuildCriterion::BulkRelativeTextured);
  std::int64_t texture_contacts = 0;
  for (int k = 0; k < 4; ++k) {
    textured->advance(1000);
    general->advance(1000);
    texture_contacts += textured->last_counters().texture_contacts;
  }
  ref.advance(4000);
  EXPECT_LT(worst_distance(textured->particles(), general->particles(), s.pipe.length), 1e-9);
  EXPECT_LT(worst_distance(textured->particles(), ref.particles(), s.pipe.length), 1e-9);
  EXPECT_LT(textured->neighbor_builds(), general->neighbor_builds());
  EXPECT_GT(texture_contacts, 0);
  std::printf("helix: %lld builds textured criterion, %lld absolute in 4000 steps\n",
              static_cast<long long>(textured->neighbor_builds()), static_cast<long long>(general->neighbor_builds()));
}

// Tolerance: rebuilds re-sort the grains by cell, which changes the order of the force sums,
// so the two criteria agree to round-off amplified by the collisions, not bit for bit. As in
// PipeValidation.FastEngineAgreesWithReferencePath, 1e-9 m (~4e-7 d) separates that from a
// missed contact (an error of the order of an overlap, >= 1e-6 m). The column is given a
// uniform fall of 2 m/s on top of fast radial motion, so the absolute criterion rebuilds every
// ~60 steps and the bulk-relative one far less often.
TEST(RebuildCriterion, BulkRelativeMatchesTheGeneralPathAndTheReference) {
  for (const char* law : {"brilliantov", "liggghts-hertz"}) {
    const Scene s = parse(std::string(R"({"contact_model":")") + law +
                          R"(","volume_fraction":0.3,"initial":{"radial_speed":0.3},"pipe":{"length":0.04}})");
    auto tex = make_texture(s);
    const Particles init = falling_column(s, tex, -2.0);
    auto bulk = make_engine(s, init, tex);
    auto general = make_engine(s, init, tex, EngineChoice::General);
    general->set_rebuild_criterion(RebuildCriterion::Absolute);
    // One fixed skin for both, so the build counts compare the criteria alone (with the rate
    // rule each criterion would choose its own skin: the bulk-relative one a smaller one).
    bulk->set_skin_rule(SkinRule{});
    general->set_skin_rule(SkinRule{});
    ReferenceSimulation ref(s, init, tex);
    ASSERT_EQ(bulk->rebuild_criterion(), RebuildCriterion::BulkRelative);
    std::int64_t contacts = 0;
    for (int k = 0; k < 4; ++k) {
      bulk->advance(1000);
      general->advance(1000);
      contacts += bulk->last_counters().pair_contacts + bulk->last_counters().wall_contacts;
    }
    ref.advance(4000);
    const double to_general = worst_distance(bulk->particles(), general->particles(), s.pipe.length);
    const double to_ref = worst_distance(bulk->particles(), ref.particles(), s.pipe.length);
    EXPECT_LT(to_general, 1e-9) << law;
    EXPECT_LT(to_ref, 1e-9) << law;
    EXPECT_LT(2 * bulk->neighbor_builds(), general->neighbor_builds()) << law;
    EXPECT_GT(contacts, static_cast<std::int64_t>(init.size()) / 4) << law;
    std::printf("%s: %lld builds bulk-relative, %lld absolute in 4000 steps; largest distance to the "
                "general path %.3g m, to the reference %.3g m\n", law, static_cast<long long>(bulk->neighbor_builds()),
                static_cast<long long>(general->neighbor_builds()), to_general, to_ref);
  }
}

TEST(RebuildCriterion, CheckpointKeepsTheCriterion) {
  const Scene s = parse(R"({"volume_fraction":0.3,"initial":{"radial_speed":0.2},"pipe":{"length":0.05}})");
  auto a = test_support::fresh_engine(s);
  a->set_rebuild_criterion(RebuildCriterion::Absolute);
  a->advance(2000);
  std::stringstream ckpt;
  a->save(ckpt);
  a->advance(3000);
  auto b = restore_engine(s, ckpt);
  EXPECT_EQ(b->rebuild_criterion(), RebuildCriterion::Absolute);
  b->advance(3000);
  EXPECT_TRUE(a->particles().x == b->particles().x);  // bit for bit (Vec3Array ==)
}

// The rate rule at its smallest skin (0.005 d_min, a gain that always asks for less): many
// builds, and still every contact the all-pairs reference has (tolerance 1e-9 m as above: the
// rebuilds reorder the force sums).
TEST(RebuildCriterion, SmallestSkinOfTheRateRuleMissesNoContact) {
  const Scene s = parse(R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"initial":{"radial_speed":0.3},
      "pipe":{"length":0.04,"texture":{"kind":"rings","pitch":0.01}}})");
  auto tex = make_texture(s);
  const Particles init = falling_column(s, tex, -2.0);
  auto e = make_engine(s, init, tex);
  const SkinRule rule = skin_rule(s);
  e->set_skin_rule({1e-6 * rule.gain, rule.d, rule.min, rule.max});
  ReferenceSimulation ref(s, init, tex);
  std::int64_t contacts = 0;
  for (int k = 0; k < 4; ++k) {
    e->advance(1000);
    contacts += e->last_counters().pair_contacts + e->last_counters().texture_contacts;
  }
  ref.advance(4000);
  EXPECT_EQ(e->neighbor_skin(), rule.min);
  EXPECT_GT(e->neighbor_builds(), 20);
  EXPECT_GT(contacts, static_cast<std::int64_t>(init.size()) / 4);
  EXPECT_LT(worst_distance(e->particles(), ref.particles(), s.pipe.length), 1e-9);
}
