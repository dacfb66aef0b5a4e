// Contact onsets (Engine::contact_onsets): scripted two-body encounters in a tiny engine. One
// impact is one onset per grain, whether or not it spans neighbour-list rebuilds, a checkpoint or
// a restore; the counts agree with the all-pairs reference path on a dense scene.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/reference_step.hpp"
#include "engine/texture.hpp"

#include "test_support.hpp"

using namespace pipeflow;

namespace {

Scene parse(const char* text) { return scene_from_json(Json::parse(text)); }

// D = 5 d = 12 mm, L = 50 mm, Table I grains of 2.4 mm (r = 1.2 mm), dt = 5e-7 s.
constexpr const char* kPlain = R"({"pipe":{"length":0.05}})";
constexpr double kR = 0.0012;  // grain radius [m]

/// Two grains at height z, on the x axis, a gap of 1e-5 m between their surfaces, approaching
/// each other at relative speed 2 v (each at v) along x; `offset` shifts the second grain along y
/// (an oblique impact when non-zero); both fall at vz.
Particles two_grains(double v, double offset, double vz) {
  Particles p;
  const double z = 0.025, gap = 1e-5;
  p.add(Vec3(-(kR + 0.5 * gap), 0, z), Vec3(v, 0, vz), kR, 2650, 0);
  p.add(Vec3(kR + 0.5 * gap, offset, z), Vec3(-v, 0, vz), kR, 2650, 0);
  return p;
}

/// Steps one at a time until a contact has begun and ended (at most max_steps); returns the steps
/// spent in contact and the neighbour-list builds during the contact.
struct Encounter {
  long contact_steps = 0;
  std::int64_t builds_during = 0;
  long first_contact_step = -1;
};
Encounter run_through(Engine& e, long max_steps) {
  Encounter out;
  std::int64_t builds_at_start = 0;
  for (long s = 0; s < max_steps; ++s) {
    e.advance(1);
    const StepCounters& c = e.last_counters();
    const bool on = c.pair_contacts + c.wall_contacts + c.texture_contacts > 0;
    if (on) {
      if (out.first_contact_step < 0) out.first_contact_step = s, builds_at_start = e.neighbor_builds();
      ++out.contact_steps;
    } else if (out.first_contact_step >= 0) {
      out.builds_during = e.neighbor_builds() - builds_at_start;
      return out;
    }
  }
  return out;
}

}  // namespace

// A head-on impact has no tangential relative velocity, so the tangential history stays exactly
// zero through the contact: a history-based onset test would count every step. With the touch
// flag it is one contact for each grain (2 in the species' grain count), no wall, no texture.
TEST(ContactOnsets, HeadOnImpactIsOneOnsetPerGrain) {
  const Scene s = parse(kPlain);
  auto e = make_engine(s, two_grains(0.1, 0, 0), {});
  const Encounter enc = run_through(*e, 20000);
  ASSERT_GE(enc.first_contact_step, 0) << "the grains never met";
  EXPECT_GT(enc.contact_steps, 20);  // Hertz contact at 0.2 m/s: tens of steps, so persistence is tested
  ASSERT_EQ(e->contact_onsets().size(), 1u);
  EXPECT_EQ(e->contact_onsets()[0].grain, 2);
  EXPECT_EQ(e->contact_onsets()[0].wall, 0);
  EXPECT_EQ(e->contact_onsets()[0].texture, 0);
  // Apart afterwards: many more steps, no new onset (they drift apart towards the wall, not
  // reaching it in 2000 steps = 1 ms at <= 0.1 m/s over 3.6 mm).
  e->advance(2000);
  EXPECT_EQ(e->contact_onsets()[0].grain, 2);
}

// An oblique, frictional impact of grains falling at 3 m/s, with the absolute rebuild criterion:
// the grains move 0.12 mm (skin/2) every 80 steps, so the list is rebuilt several times during
// the contact. The contact carried across the rebuilds stays one contact.
TEST(ContactOnsets, ContactAcrossNeighbourRebuildsIsOneOnset) {
  const Scene s = parse(kPlain);
  // Falling at 10 m/s under the absolute criterion: the skin rule's largest skin, 0.4 d, lasts
  // 0.4 d / 2 / (10 m/s dt) = 96 steps, so the glancing contact spans rebuilds.
  auto e = make_engine(s, two_grains(0.1, 0.8 * kR, -10.0), {});
  e->set_rebuild_criterion(RebuildCriterion::Absolute);
  const Encounter enc = run_through(*e, 20000);
  ASSERT_GE(enc.first_contact_step, 0);
  EXPECT_GE(enc.builds_during, 2) << "the scenario must span rebuilds to test anything; contact steps "
                                  << enc.contact_steps;
  EXPECT_EQ(e->contact_onsets()[0].grain, 2);
}

// Checkpoint in the middle of the contact, restore into a new engine (as a resumed run does):
// the same single onset, and the state bit-identical to the uninterrupted run.
TEST(ContactOnsets, ContactAcrossACheckpointIsOneOnset) {
  const Scene s = parse(kPlain);
  auto a = make_engine(s, two_grains(0.1, 0.8 * kR, -3.0), {});
  const Encounter enc = run_through(*a, 20000);
  ASSERT_GE(enc.first_contact_step, 0);
  ASSERT_GT(enc.contact_steps, 10);
  const long total = enc.first_contact_step + enc.contact_steps + 500;
  a->advance(total - a->step_count());

  auto b = make_engine(s, two_grains(0.1, 0.8 * kR, -3.0), {});
  b->advance(enc.first_contact_step + enc.contact_steps / 2 + 1);  // mid-contact
  ASSERT_GT(b->last_counters().pair_contacts, 0);
  ASSERT_EQ(b->contact_onsets()[0].grain, 2);
  std::stringstream ckpt;
  b->save(ckpt);
  auto c = restore_engine(s, ckpt);
  EXPECT_EQ(c->contact_onsets()[0].grain, 2);
  c->advance(total - c->step_count());
  EXPECT_EQ(c->contact_onsets()[0].grain, 2);
  EXPECT_EQ(c->contact_onsets()[0].grain, a->contact_onsets()[0].grain);
  ASSERT_EQ(c->particles().size(), a->particles().size());
  EXPECT_TRUE(c->particles().x == a->particles().x);  // bit for bit (Vec3Array ==)
  EXPECT_TRUE(c->particles().v == a->particles().v);
}

// A grain thrown obliquely at the cylinder: one wall onset, no grain or texture onset.
TEST(ContactOnsets, WallImpactIsOneWallOnset) {
  const Scene s = parse(kPlain);
  const double R = s.pipe_radius();
  Particles p;
  p.add(Vec3(R - kR - 1e-5, 0, 0.025), Vec3(0.2, 0.05, 0), kR, 2650, 0);  // towards the wall, obliquely
  auto e = make_engine(s, std::move(p), {});
  const Encounter enc = run_through(*e, 20000);
  ASSERT_GE(enc.first_contact_step, 0);
  EXPECT_GT(enc.contact_steps, 10);
  EXPECT_EQ(e->contact_onsets()[0].wall, 1);
  EXPECT_EQ(e->contact_onsets()[0].grain, 0);
  EXPECT_EQ(e->contact_onsets()[0].texture, 0);
}

TEST(ContactOnsets, TextureImpactIsOneTextureOnset) {
  const Scene s = parse(R"({"pipe":{"length":0.05,"texture":{"kind":"rings","pitch":0.025}}})");
  auto tex = make_texture(s);
  ASSERT_FALSE(tex.empty());
  const TextureSphere t = tex.front();  // centre on the cylinder (rho = R), radius 1.2 mm
  // Place the grain on the line from the sphere's centre towards the axis, 1e-5 m off contact,
  // moving at it: it touches the sphere at rho = R - r_t - r, far from the cylinder (rho > R - r).
  const Vec3 inward = Vec3(-t.x.x(), -t.x.y(), 0).normalized();
  Particles p;
  p.add(t.x + (t.radius + kR + 1e-5) * inward, -0.2 * inward, kR, 2650, 0);
  auto e = make_engine(s, std::move(p), tex);
  const Encounter enc = run_through(*e, 20000);
  ASSERT_GE(enc.first_contact_step, 0);
  EXPECT_GT(enc.contact_steps, 10);
  EXPECT_EQ(e->contact_onsets()[0].texture, 1);
  EXPECT_EQ(e->contact_onsets()[0].wall, 0);
  EXPECT_EQ(e->contact_onsets()[0].grain, 0);
}

// Two species: a pair onset counts once for the species of each grain.
TEST(ContactOnsets, PairOnsetCountsForEachGrainsSpecies) {
  const Scene s = parse(R"({"pipe":{"length":0.05},
      "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0018,"volume_share":0.5}]})");
  Particles p;
  const double r2 = 0.0009, z = 0.025, gap = 1e-5;
  p.add(Vec3(-(kR + 0.5 * gap), 0, z), Vec3(0.1, 0, 0), kR, 2650, 0);
  p.add(Vec3(r2 + 0.5 * gap, 0, z), Vec3(-0.1, 0, 0), r2, 2650, 1);
  auto e = make_engine(s, std::move(p), {});
  ASSERT_TRUE(e->variant().polydisperse);
  const Encounter enc = run_through(*e, 20000);
  ASSERT_GE(enc.first_contact_step, 0);
  ASSERT_EQ(e->contact_onsets().size(), 2u);
  EXPECT_EQ(e->contact_onsets()[0].grain, 1);
  EXPECT_EQ(e->contact_onsets()[1].grain, 1);
}

// A dense binary scene with texture, fast radial motion and thousands of contacts: the fast
// engine's counts equal the specialised-vs-general path bit for bit, and the all-pairs reference
// (history in a map keyed by ids; an onset is a new map entry). Trajectories of the fast and the
// reference path differ by round-off (< 1e-9 m, pipe_validation_test.cpp), which could flip a
// contact that only grazes by less than that; none does in this scene, so the counts are equal.
TEST(ContactOnsets, CountsAgreeWithTheReferencePath) {
  const Scene s = parse(R"({"volume_fraction":0.3,"initial":{"radial_speed":0.3},
      "pipe":{"length":0.04,"texture":{"kind":"helix","pitch":0.02}},
      "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0016,"volume_share":0.5}]})");
  auto tex = make_texture(s);
  auto init = make_initial_state(s, tex);
  ReferenceSimulation ref(s, init.particles, tex);
  auto fast = make_engine(s, init.particles, tex);
  auto general = make_engine(s, init.particles, tex, EngineChoice::General);
  fast->advance(4000);
  general->advance(4000);
  ref.advance(4000);
  std::int64_t total = 0;
  for (std::size_t sp = 0; sp < 2; ++sp) {
    const ContactOnsets &a = fast->contact_onsets()[sp], &g = general->contact_onsets()[sp],
                        &r = ref.contact_onsets()[sp];
    EXPECT_EQ(a.grain, g.grain) << sp;
    EXPECT_EQ(a.wall, g.wall) << sp;
    EXPECT_EQ(a.texture, g.texture) << sp;
    EXPECT_EQ(a.grain, r.grain) << sp;
    EXPECT_EQ(a.wall, r.wall) << sp;
    EXPECT_EQ(a.texture, r.texture) << sp;
    EXPECT_GT(a.grain, 0) << sp;
    EXPECT_GT(a.wall + a.texture, 0) << sp;
    total += a.grain + a.wall + a.texture;
  }
  EXPECT_GT(total, static_cast<std::int64_t>(init.particles.size()));  // many onsets per grain
  EXPECT_GT(fast->neighbor_builds(), 2);
}

TEST(ContactOnsets, OlderCheckpointFormatsAreRefusedByName) {
  const Scene s = parse(kPlain);
  auto e = make_engine(s, two_grains(0.1, 0, 0), {});
  std::stringstream ckpt;
  e->save(ckpt);
  // The magic 0x35'50'4b'43'57'4f'4c'46 is written little-endian: the bytes "FLOWCKP5".
  const std::string bytes = ckpt.str();
  ASSERT_EQ(bytes.substr(0, 8), "FLOWCKP5");
  // Before onset counting; before the adaptive step; before the skin followed the rate.
  for (const char format : {'2', '3', '4'}) {
    std::string older = bytes;
    older[7] = format;
    std::stringstream old(older);
    try {
      restore_engine(s, old);
      FAIL() << "a format-" << format << " checkpoint was accepted";
    } catch (const std::runtime_error& err) {
      EXPECT_NE(std::string(err.what()).find(std::string("format ") + format), std::string::npos) << err.what();
    }
  }
}
