// Numerical stress at the edges of the accepted input: the largest accepted time step, stiff
// grains, violent impacts, dense packings. Each run must stay finite and bounded.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/engine.hpp"
#include "engine/impact.hpp"
#include "engine/init.hpp"
#include "engine/texture.hpp"

#include "test_support.hpp"

using namespace pipeflow;

namespace {
auto fresh(const Scene& s, EngineChoice c = EngineChoice::Specialized) { return test_support::fresh_engine(s, c); }
void expect_sane(const Engine& e, double max_overlap_ratio) {
  const Particles& p = e.particles();
  const double R = e.scene().pipe_radius();
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p.x[i].allFinite() && p.v[i].allFinite() && p.omega[i].allFinite()) << "NaN at grain " << i;
    ASSERT_LT(std::hypot(p.x[i].x(), p.x[i].y()), R) << "grain outside the pipe";
  }
  EXPECT_LT(e.interval_max_overlap_ratio(), max_overlap_ratio);
}
}  // namespace

TEST(Stress, LargestAcceptedTimeStepStaysStable) {
  // dt = 0.3 T_R (the validation limit): a dense, fast, textured pipe must stay finite with
  // overlaps below 5 % of a diameter (a Hertz contact at 1 m/s peaks near 1.4 %, §1a).
  Scene s = scene_from_json(Json::parse(R"({"volume_fraction":0.4,"initial":{"radial_speed":1.0},
      "pipe":{"length":0.05,"texture":{"kind":"helix","pitch":0.025}}})"));
  s.time.dt = kMaxDtOverRayleigh * s.rayleigh_time();
  auto e = fresh(s);
  e->advance(20000);
  expect_sane(*e, 0.05);
}

TEST(Stress, StiffGrainsAtTheirOwnLimit) {
  // Y = 1e10 Pa: T_R shrinks 10x; at 0.2 T_R the run must behave as the soft one does.
  Scene s = scene_from_json(Json::parse(R"({"material":{"young_modulus":1e10},"volume_fraction":0.3,
      "initial":{"radial_speed":0.5},"pipe":{"length":0.03}})"));
  s.time.dt = 0.2 * s.rayleigh_time();
  auto e = fresh(s);
  e->advance(20000);
  expect_sane(*e, 0.01);
}

TEST(Stress, ViolentImpactsRemainPhysical) {
  // 10 m/s head-on and oblique impacts at the default dt: 0 < e < 1, overlap well below the
  // radius, for both laws and both targets.
  for (auto model : {ContactModel::Brilliantov, ContactModel::LiggghtsHertz})
    for (auto target : {ImpactTarget::Sphere, ImpactTarget::Wall})
      for (double angle : {0.0, 45.0}) {
        ImpactSetup s;
        s.model = model;
        s.target = target;
        s.speed = 10;
        s.angle_deg = angle;
        const ImpactResult r = simulate_impact(s);
        EXPECT_GT(r.normal_restitution, 0.0);
        EXPECT_LT(r.normal_restitution, 1.0);
        EXPECT_LT(r.max_overlap, 0.1 * 0.0024);
        EXPECT_TRUE(std::isfinite(r.angular_velocity_after));
      }
}

TEST(Stress, DenseNarrowPipeHoldsWithoutBlowingUp) {
  // phi = 0.45 at D/d = 3 (near jamming): 40,000 steps, grains stay inside, overlaps bounded.
  const Scene s = scene_from_json(Json::parse(R"({"volume_fraction":0.45,"pipe":{"length":0.05,"aspect_ratio":3}})"));
  auto e = fresh(s);
  e->advance(40000);
  expect_sane(*e, 0.02);
}
