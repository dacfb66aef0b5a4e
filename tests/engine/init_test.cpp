// The dense initializer: reaches the fractions the issue requires without overlaps.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/init.hpp"
#include "engine/texture.hpp"

using namespace pipeflow;

namespace {
Scene scene(double aspect, double phi, double length, const std::string& texture = R"({"kind":"none"})") {
  Json j = Json::object();
  j["pipe"] = {{"aspect_ratio", aspect}, {"length", length}, {"texture", Json::parse(texture)}};
  j["volume_fraction"] = phi;
  return scene_from_json(j);
}

/// Brute-force check of the final state: returns the largest overlap ratio (pairs, wall, texture).
double worst_overlap(const Scene& s, const Particles& p, const std::vector<TextureSphere>& tex) {
  const double L = s.pipe.length, R = s.pipe_radius();
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      Vec3 d = p.x[i] - p.x[j];
      d.z() -= L * std::round(d.z() / L);
      worst = std::max(worst, (p.radius[i] + p.radius[j] - d.norm()) / (2 * std::min(p.radius[i], p.radius[j])));
    }
    worst = std::max(worst, (std::hypot(p.x[i].x(), p.x[i].y()) - (R - p.radius[i])) / (2 * p.radius[i]));
    for (const auto& t : tex) {
      Vec3 d = p.x[i] - t.x;
      d.z() -= L * std::round(d.z() / L);
      worst = std::max(worst, (p.radius[i] + t.radius - d.norm()) / (2 * std::min(p.radius[i], t.radius)));
    }
    EXPECT_GE(p.x[i].z(), 0.0);
    EXPECT_LT(p.x[i].z(), L);
  }
  return worst;
}
}  // namespace

TEST(Init, ReachesPhi045AtAspectRatio3) {
  // Issue requirement: phi = 0.45 in pipes down to D/d = 3 (RSA stalls near 0.3 there).
  const Scene s = scene(3, 0.45, 0.3);
  const InitialState st = make_initial_state(s, {});
  EXPECT_NEAR(st.achieved_fraction, 0.45, 0.002);
  EXPECT_LE(worst_overlap(s, st.particles, {}), kInitialOverlapTolerance * 1.0001);
  EXPECT_LE(st.max_overlap_ratio, kInitialOverlapTolerance);
}

TEST(Init, ReachesPhi05AtAspectRatio5WithHelix) {
  const Scene s = scene(5, 0.5, 0.15, R"({"kind":"helix","pitch":0.05})");
  const auto tex = make_texture(s);
  const InitialState st = make_initial_state(s, tex);
  EXPECT_NEAR(st.achieved_fraction, 0.5, 0.002);
  EXPECT_LE(worst_overlap(s, st.particles, tex), kInitialOverlapTolerance * 1.0001);
}

TEST(Init, VelocitiesFollowThePaper) {
  const Scene s = scene(5, 0.2, 0.2);
  const InitialState st = make_initial_state(s, {});
  double mean_abs = 0;
  for (const Vec3& v : st.particles.v.to_vector()) {
    EXPECT_LE(std::fabs(v.x()), 0.014);
    EXPECT_LE(std::fabs(v.y()), 0.014);
    EXPECT_EQ(v.z(), 0.0);
    mean_abs += std::fabs(v.x());
  }
  // Uniform in [-v_t, v_t]: E|v_x| = v_t / 2; with ~600 grains the sample mean is within 10 %.
  mean_abs /= static_cast<double>(st.particles.size());
  EXPECT_NEAR(mean_abs, 0.007, 0.0007);
}

TEST(Init, SameSeedSameState) {
  const Scene s = scene(5, 0.3, 0.1);
  const InitialState a = make_initial_state(s, {}), b = make_initial_state(s, {});
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) ASSERT_EQ(a.particles.x[i], b.particles.x[i]);
}

TEST(Init, ImpossibleFractionIsAClearError) {
  // phi = 0.6 in a D/d = 1.5 pipe: far above what such a narrow channel can hold.
  const Scene s = scene(1.5, 0.6, 0.05);
  try {
    make_initial_state(s, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.issues()[0].path, "volume_fraction");
    EXPECT_NE(std::string(e.what()).find("lower the volume fraction"), std::string::npos);
  }
}
