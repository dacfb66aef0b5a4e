// The Verlet list finds every pair within the cut-off, and contact history follows the grains.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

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
  const auto tex = make_texture(s);
  Particles p = make_initial_state(s, tex).particles;
  NeighborList nl;
  nl.configure({s.pipe_radius(), s.pipe.length, 0.0012, 0.3e-3}, tex);
  nl.build(p);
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
  // engine.cpp neighbor_skin: 0.1 d_min sqrt(dt / 5e-7 s), clamped to [0.1, 0.2] d_min.
  Scene s = scene_from_json(Json::object());
  EXPECT_DOUBLE_EQ(neighbor_skin(s), 0.1 * 0.0024);
  s.time.dt = 1.125e-6;  // sqrt(2.25) = 1.5
  EXPECT_NEAR(neighbor_skin(s), 0.15 * 0.0024, 1e-15);
  s.time.dt = 8.3e-6;  // sqrt(16.6) = 4.07 -> capped
  EXPECT_DOUBLE_EQ(neighbor_skin(s), 0.2 * 0.0024);
  s.time.dt = 1e-7;  // below the anchor: never under 0.1 d
  EXPECT_DOUBLE_EQ(neighbor_skin(s), 0.1 * 0.0024);
}
