// The Verlet list finds every pair within the cut-off, and contact history follows the grains.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include <tbb/task_arena.h>

#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/neighbors.hpp"
#include "engine/texture.hpp"

using namespace pipeflow;

namespace {
Scene small_scene() {
  return scene_from_json(Json::parse(
      R"({"volume_fraction":0.35,"pipe":{"length":0.1,"aspect_ratio":5,"texture":{"kind":"helix","pitch":0.02}}})"));
}

/// small_scene's initial grains in p, and a list (skin 0.3 mm) built over them.
NeighborList built_list(const Scene& s, Particles& p) {
  const auto tex = make_texture(s);
  p = make_initial_state(s, tex).particles;
  NeighborList nl;
  nl.configure({s.pipe_radius(), s.pipe.length, 0.0012, 0.3e-3}, tex);
  nl.build(p);
  return nl;
}

/// Every array of two particle sets and two lists, bit for bit (Vec3 == compares exactly).
void expect_same(const Particles& a, const Particles& b, const NeighborList& la, const NeighborList& lb,
                 const std::string& at) {
  EXPECT_TRUE(a.x == b.x && a.v == b.v && a.omega == b.omega && a.f == b.f && a.tau == b.tau) << at;
  EXPECT_TRUE(a.wall_spring == b.wall_spring && a.wall_touch == b.wall_touch) << at;
  EXPECT_TRUE(a.radius == b.radius && a.mass == b.mass && a.inv_mass == b.inv_mass && a.inv_inertia == b.inv_inertia)
      << at;
  EXPECT_TRUE(a.species == b.species && a.id == b.id) << at;
  EXPECT_EQ(la.start, lb.start) << at;
  EXPECT_EQ(la.partner, lb.partner) << at;
  EXPECT_EQ(la.spring, lb.spring) << at;
  EXPECT_EQ(la.touch, lb.touch) << at;
  EXPECT_EQ(la.tstart, lb.tstart) << at;
  EXPECT_EQ(la.tpartner, lb.tpartner) << at;
  EXPECT_EQ(la.tspring, lb.tspring) << at;
  EXPECT_EQ(la.ttouch, lb.ttouch) << at;
  EXPECT_TRUE(la.x_at_build == lb.x_at_build) << at;
}
}  // namespace

TEST(Neighbors, ListHoldsExactlyThePairsWithinTheCutoff) {
  const Scene s = small_scene();
  const auto tex = make_texture(s);
  Particles p = make_initial_state(s, tex).particles;
  NeighborList nl;
  const double skin = 0.3e-3;
  nl.configure({s.pipe_radius(), s.pipe.length, 0.0012, skin}, tex);
  nl.build(p);
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed, truth, tlisted, ttruth;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (auto k = nl.start[i]; k < nl.start[i + 1]; ++k)
      listed.insert({std::min(p.id[i], p.id[nl.partner[k]]), std::max(p.id[i], p.id[nl.partner[k]])});
    for (auto k = nl.tstart[i]; k < nl.tstart[i + 1]; ++k) tlisted.insert({p.id[i], nl.tpartner[k]});
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      Vec3 d = p.x[i] - p.x[j];
      d.z() -= s.pipe.length * std::round(d.z() / s.pipe.length);
      if (d.norm() < p.radius[i] + p.radius[j] + skin)
        truth.insert({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
    for (std::uint32_t t = 0; t < nl.texture().size(); ++t) {
      Vec3 d = p.x[i] - nl.texture()[t].x;
      d.z() -= s.pipe.length * std::round(d.z() / s.pipe.length);
      if (d.norm() < p.radius[i] + nl.texture()[t].radius + skin) ttruth.insert({p.id[i], t});
    }
  }
  EXPECT_EQ(listed, truth);
  EXPECT_EQ(tlisted, ttruth);
  EXPECT_GT(truth.size(), p.size());  // dense enough that the test means something
  EXPECT_GT(ttruth.size(), 10u);
}

TEST(Neighbors, HistoryFollowsTheGrainsAcrossRebuilds) {
  const Scene s = small_scene();
  Particles p;
  NeighborList nl = built_list(s, p);
  // Tag every entry with a value derived from the ids, as seen from the first body; it is
  // antisymmetric, tag(a, b) = -tag(b, a), as a tangential history is.
  auto tag = [](std::uint32_t a, std::uint32_t b) {
    const double x = a, y = b;
    return Vec3(x - y, x * x - y * y, std::sqrt(x) - std::sqrt(y));
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (auto k = nl.start[i]; k < nl.start[i + 1]; ++k) nl.spring[k] = tag(p.id[i], p.id[nl.partner[k]]);
    for (auto k = nl.tstart[i]; k < nl.tstart[i + 1]; ++k) nl.tspring[k] = Vec3(p.id[i], nl.tpartner[k], 7);
  }
  // Scramble the slots, then rebuild: the list is re-sorted by cell and must find its history.
  std::vector<std::uint32_t> order(p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>((k * 7919) % order.size());
  p.permute(order);
  std::vector<std::uint32_t> inverse(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) inverse[order[k]] = static_cast<std::uint32_t>(k);
  // Translate the old CSR to the scrambled slot numbering (what the engine would hold).
  NeighborList moved = nl;
  moved.start.assign(p.size() + 1, 0);
  moved.partner.clear();
  moved.spring.clear();
  moved.tstart.assign(p.size() + 1, 0);
  moved.tpartner.clear();
  moved.tspring.clear();
  for (std::size_t newi = 0; newi < p.size(); ++newi) {
    const std::uint32_t oldi = order[newi];
    moved.start[newi] = static_cast<std::uint32_t>(moved.partner.size());
    for (auto k = nl.start[oldi]; k < nl.start[oldi + 1]; ++k) {
      moved.partner.push_back(inverse[nl.partner[k]]);
      moved.spring.push_back(nl.spring[k]);
    }
    moved.tstart[newi] = static_cast<std::uint32_t>(moved.tpartner.size());
    for (auto k = nl.tstart[oldi]; k < nl.tstart[oldi + 1]; ++k) {
      moved.tpartner.push_back(nl.tpartner[k]);
      moved.tspring.push_back(nl.tspring[k]);
    }
  }
  moved.start[p.size()] = static_cast<std::uint32_t>(moved.partner.size());
  moved.tstart[p.size()] = static_cast<std::uint32_t>(moved.tpartner.size());
  moved.build(p);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (auto k = moved.start[i]; k < moved.start[i + 1]; ++k) {
      ASSERT_EQ(moved.spring[k], tag(p.id[i], p.id[moved.partner[k]])) << "pair history lost or mis-oriented";
      ++checked;
    }
    for (auto k = moved.tstart[i]; k < moved.tstart[i + 1]; ++k)
      ASSERT_EQ(moved.tspring[k], Vec3(p.id[i], moved.tpartner[k], 7));
  }
  EXPECT_GT(checked, p.size());
}

TEST(Neighbors, SkinGrowsAsTheSquareRootOfTheTimeStep) {
  // engine.cpp first_neighbor_skin: 0.1 d_min sqrt(dt / 5e-7 s), clamped to [0.1, 0.2] d_min.
  Scene s = scene_from_json(Json::object());
  EXPECT_DOUBLE_EQ(first_neighbor_skin(s), 0.1 * 0.0024);
  s.time.dt = 1.125e-6;  // sqrt(2.25) = 1.5
  EXPECT_NEAR(first_neighbor_skin(s), 0.15 * 0.0024, 1e-15);
  s.time.dt = 8.3e-6;  // sqrt(16.6) = 4.07 -> capped
  EXPECT_DOUBLE_EQ(first_neighbor_skin(s), 0.2 * 0.0024);
  s.time.dt = 1e-7;  // below the anchor: never under 0.1 d
  EXPECT_DOUBLE_EQ(first_neighbor_skin(s), 0.1 * 0.0024);
}

// SkinRule (neighbors.hpp): u = s / (2 n) from the last build, s' = gain sqrt(u d), clamped, and
// s kept while s' lies within a factor 1.2 of it.
// Hand values: s = 0.24 mm used for n = 8000 steps gives u = 1.5e-8 m/step, and with gain 12,
// d = 2.4 mm: sqrt(1.5e-8 * 2.4e-3) = 6e-6 m, s' = 7.2e-5 m (0.03 d).
TEST(Neighbors, SkinRuleGoesAsTheSquareRootOfTheRate) {
  const double d = 2.4e-3;
  const SkinRule r{12, d, 0.02 * d, 0.4 * d};
  EXPECT_NEAR(r.next(2.4e-4, 8000), 7.2e-5, 1e-18);
  EXPECT_NEAR(r.next(2.4e-4, 2000), 1.44e-4, 1e-18);          // four times the rate: twice the skin
  EXPECT_NEAR(r.next(1.2e-4, 4000), r.next(2.4e-4, 8000), 1e-18);  // the same rate, the same skin
  EXPECT_EQ(r.next(2.4e-4, 1), 0.4 * d);                      // clamped above ...
  EXPECT_EQ(r.next(2.4e-4, 0), 0.4 * d);                      // (no steps counts as one)
  EXPECT_EQ(r.next(2.4e-4, std::int64_t{1} << 50), 0.02 * d);  // ... and below
  EXPECT_EQ(SkinRule{}.next(2.4e-4, 10), 2.4e-4);              // gain 0: the skin stays
  // Held within a factor 1.2: s = 8.4e-5 m for 2800 steps and s = 9e-5 m for 3000 steps both give
  // u = 1.5e-8 m/step, so the rule's value 7.2e-5 m; 8.4 / 7.2 = 1.17 holds, 9 / 7.2 = 1.25 moves.
  EXPECT_EQ(r.next(8.4e-5, 2800), 8.4e-5);
  EXPECT_NEAR(r.next(9e-5, 3000), 7.2e-5, 1e-18);
}

TEST(Neighbors, SkinOutsideTheRuleIsRefused) {
  const Scene s = small_scene();
  const auto tex = make_texture(s);
  const double d = 2.4e-3;
  NeighborList nl;
  // The first skin must lie within the rule's bounds.
  EXPECT_THROW(nl.configure({s.pipe_radius(), s.pipe.length, 0.0012, 0.5 * d, {12, d, 0.02 * d, 0.4 * d}}, tex),
               std::invalid_argument);
  nl.configure({s.pipe_radius(), s.pipe.length, 0.0012, 0.1 * d, {12, d, 0.02 * d, 0.4 * d}}, tex);
  EXPECT_TRUE(nl.valid_skin(0.4 * d));
  EXPECT_FALSE(nl.valid_skin(0.41 * d));
  EXPECT_FALSE(nl.valid_skin(0.01 * d));
  EXPECT_FALSE(nl.valid_skin(std::nan("")));
  EXPECT_THROW(nl.set_skin(0.5 * d), std::invalid_argument);
  // A rule whose largest skin exceeds what the texture bins were sized for is refused.
  EXPECT_THROW(nl.set_rule({12, d, 0.02 * d, 0.8 * d}), std::invalid_argument);
  EXPECT_EQ(nl.rule().max, 0.4 * d);  // and the old rule stays
}

// The skins a run chooses follow its displacement rate: a column falling four times as fast,
// rebuilt by absolute motion, chooses about twice the skin (sqrt 4). Each run holds its skin
// while the rule's value stays within a factor 1.2 of it, so the ratio lies in [2 / 1.2, 2 * 1.2]
// (a skin linear in the rate would give 4, a fixed one 1).
TEST(Neighbors, RunsChooseSkinsAsTheSquareRootOfTheirSpeed) {
  const Scene s = scene_from_json(Json::parse(
      R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"initial":{"radial_speed":0.02},"pipe":{"length":0.04}})"));
  const auto tex = make_texture(s);
  double skin[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    Particles init = make_initial_state(s, tex).particles;
    for (std::size_t i = 0; i < init.size(); ++i) init.v[i].z() = k == 0 ? -1.0 : -4.0;
    auto e = make_engine(s, init, tex);
    e->set_rebuild_criterion(RebuildCriterion::Absolute);
    e->advance(3000);
    ASSERT_GE(e->neighbor_builds(), 3);
    skin[k] = e->neighbor_skin();
  }
  EXPECT_GT(skin[1] / skin[0], 2 / 1.2);
  EXPECT_LT(skin[1] / skin[0], 2 * 1.2);
}

// The blocked build (threads inside a run) gives the serial build's lists and order, including
// the histories carried over, for any number of blocks; on a 3-thread arena so the blocks run
// concurrently (TSan checks them in scripts/sanitize.sh thread).
TEST(Neighbors, BlockedBuildGivesTheSerialListsWhateverTheBlocks) {
  const Scene s = small_scene();
  Particles p;
  NeighborList nl = built_list(s, p);
  // Histories and flags on every other entry, then every grain moved by up to 0.4 mm: grains
  // change cells (a new order) and pairs enter and leave the list.
  for (std::size_t k = 0; k < nl.partner.size(); k += 2) {
    const auto q = static_cast<double>(k);
    nl.spring[k] = Vec3(q, 1.0 / (q + 1), -2.0), nl.touch[k] = 1;
  }
  for (std::size_t k = 0; k < nl.tpartner.size(); k += 2) {
    const auto q = static_cast<double>(k);
    nl.tspring[k] = Vec3(q, 3, 1.0 / (q + 1)), nl.ttouch[k] = 1;
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    p.x[i] += 4e-4 * Vec3(std::sin(1.0 * p.id[i]), std::cos(3.0 * p.id[i]), std::sin(7.0 * p.id[i]));
  NeighborList serial = nl;
  Particles ps = p;
  serial.build(ps);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < p.size(); ++i) moved += ps.id[i] != p.id[i];
  ASSERT_GT(moved, p.size() / 10) << "the build should reorder the grains";
  ASSERT_GT(serial.tpartner.size(), 10u);
  tbb::task_arena arena(3);
  for (const std::size_t blocks : {2, 3, 7, 64, 5000}) {
    NeighborList blocked = nl;
    Particles pb = p;
    arena.execute([&] { blocked.build(pb, blocks); });
    expect_same(ps, pb, serial, blocked, std::to_string(blocks) + " blocks");
  }
  // A non-finite position: the same error, naming the first such grain in slot order.
  Particles bad = p;
  bad.x[p.size() / 2] = Vec3(NAN, 0, 0);
  bad.x[p.size() - 1] = Vec3(0, 0, INFINITY);
  auto message = [&](std::size_t blocks) {
    NeighborList l = nl;
    Particles q = bad;
    try {
      arena.execute([&] { l.build(q, blocks); });
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string expected = "grain " + std::to_string(p.id[p.size() / 2]) + " has a non-finite position";
  EXPECT_NE(message(1).find(expected), std::string::npos) << message(1);
  EXPECT_EQ(message(3), message(1));
}
