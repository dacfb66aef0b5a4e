// Texture generators: counts, positions on the wall surface, spacing and periodicity.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/texture.hpp"

using namespace pipeflow;

namespace {
Scene scene_with(const std::string& tex, double aspect = 5) {
  Json j = parse_json_text(R"({"pipe":{"texture":)" + tex + "}}", "t");
  j["pipe"]["aspect_ratio"] = aspect;
  return scene_from_json(j);
}
double periodic_dist(const Vec3& a, const Vec3& b, double L) {
  Vec3 d = a - b;
  d.z() -= L * std::round(d.z() / L);
  return d.norm();
}
}  // namespace

TEST(Texture, NoneIsEmpty) { EXPECT_TRUE(make_texture(scene_with(R"({"kind":"none"})")).empty()); }

TEST(Texture, HelixCountAndPlacement) {
  // D/d = 5, lambda = 50 mm: 20 turns of arc sqrt((pi 12 mm)^2 + (50 mm)^2) = 62.62 mm each,
  // 1.2524 m / 2.4 mm = 521.8 -> 522 spheres (the count LIGGGHTS was given in the issue).
  const Scene s = scene_with(R"({"kind":"helix","pitch":0.05})");
  const auto t = make_texture(s);
  ASSERT_EQ(t.size(), 522u);
  const double R = s.pipe_radius();
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(std::hypot(t[k].x.x(), t[k].x.y()), R, 1e-15);
    EXPECT_DOUBLE_EQ(t[k].radius, 0.0012);
    // Neighbours along the helix are one arc spacing (~ one diameter) apart, never overlapping.
    const double gap = periodic_dist(t[k].x, t[(k + 1) % t.size()].x, 1.0);
    EXPECT_GT(gap, 0.0024 * 0.99);
    EXPECT_LT(gap, 0.0024 * 1.01);
  }
}

TEST(Texture, HelixStartsAreRotatedCopies) {
  const Scene s = scene_with(R"({"kind":"helix","pitch":0.1,"starts":3})");
  const auto t = make_texture(s);
  ASSERT_EQ(t.size() % 3, 0u);
  const std::size_t n = t.size() / 3;
  // Start 1 is start 0 rotated by 120 degrees about the axis.
  const double c = std::cos(2 * kPi / 3), sn = std::sin(2 * kPi / 3);
  for (std::size_t k = 0; k < n; k += 17) {
    const Vec3 a = t[k].x, b = t[n + k].x;
    EXPECT_NEAR(b.x(), c * a.x() - sn * a.y(), 1e-12);
    EXPECT_NEAR(b.y(), sn * a.x() + c * a.y(), 1e-12);
    EXPECT_DOUBLE_EQ(b.z(), a.z());
  }
}

TEST(Texture, RingsCount) {
  // floor(2 pi R / d) = floor(pi * 5) = 15 spheres per ring, 1 m / 0.02 m = 50 rings.
  const auto t = make_texture(scene_with(R"({"kind":"rings","pitch":0.02})"));
  EXPECT_EQ(t.size(), 750u);
}

TEST(Texture, RandomIsNonOverlappingAndSeeded) {
  const Scene s = scene_with(R"({"kind":"random","count":400,"seed":7})");
  const auto t = make_texture(s);
  ASSERT_EQ(t.size(), 400u);
  for (std::size_t a = 0; a < t.size(); ++a)
    for (std::size_t b = a + 1; b < t.size(); ++b) ASSERT_GE(periodic_dist(t[a].x, t[b].x, 1.0), 0.0024);
  const auto again = make_texture(s);
  EXPECT_EQ(again[17].x, t[17].x);
  const auto other = make_texture(scene_with(R"({"kind":"random","count":400,"seed":8})"));
  EXPECT_NE(other[17].x, t[17].x);
}

TEST(Texture, RandomCoverage) {
  // coverage 0.1: N = 0.1 * 2 pi R L / (pi (d/2)^2) = 0.1 * 2 * 6 mm * 1 m / 1.44 mm^2 = 833.3 -> 833
  const auto t = make_texture(scene_with(R"({"kind":"random","coverage":0.1})"));
  EXPECT_EQ(t.size(), 833u);
}
