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
  // 10 m/s head-on and oblique (45 deg) impacts at the default dt, for both laws and both
  // targets, with the default material (Table I: Y = 1e8 Pa, nu = 0.24, e = 0.5 at 0.15 m/s):
  // the normal restitution is the law's to the integrator's bias, no energy is made, and the
  // overlap stays below the elastic Hertz peak.
  //   The law's e (independent references): liggghts-hertz e = 0.5 at every speed
  //   (contact reference notes §1c, docs/validation.md). brilliantov, A_n from e = 0.5 at 0.15 m/s for a pair:
  //   e(10 m/s) = 0.261994, e(5) = 0.297870, e(3) = 0.325613 (§1b table); a wall of the same
  //   material has R* = r, m* = m, so k/m* is 1/sqrt(2) of the pair's and e, a function of
  //   A_n (k/m*)^(2/5) v^(1/5), is the pair's at v/2: 0.297870 at 10 m/s, and at v_n = 10 cos 45 =
  //   7.07 m/s between e(5) and e(3) (e falls with v). An oblique pair has no such reference: its
  //   contact normal turns while the spheres slide past each other, so e along the initial normal
  //   is not the law's; it is held to the same run at dt/16 instead.
  //   The bias: velocity Verlet is first order in e; its mean error is about -0.15/N to -0.19/N
  //   at N = t_c/dt steps per contact and the worst case over contact phases up to 2.1x that
  //   (docs/performance.md, the dt table, and the reference notes §1d): |error| <= 0.4/N, with N
  //   counted in each run (here 139...193; at dt/16 over 2000).
  const Material m;
  const double d = 0.0024, r = 0.5 * d, rho = 2650, mass = rho * 4.0 / 3.0 * M_PI * r * r * r;
  for (auto model : {ContactModel::Brilliantov, ContactModel::LiggghtsHertz})
    for (auto target : {ImpactTarget::Sphere, ImpactTarget::Wall})
      for (double angle : {0.0, 45.0}) {
        const bool wall = target == ImpactTarget::Wall, brill = model == ContactModel::Brilliantov;
        SCOPED_TRACE(testing::Message() << (brill ? "brilliantov" : "liggghts-hertz") << (wall ? " wall " : " pair ")
                                        << angle << " deg");
        ImpactSetup s;
        s.model = model;
        s.target = target;
        s.speed = 10;
        s.angle_deg = angle;
        const ImpactResult res = simulate_impact(s);
        ImpactSetup fine_setup = s;
        fine_setup.dt = s.dt / 16;
        const ImpactResult fine = simulate_impact(fine_setup);
        const double n_steps = res.contact_duration / s.dt, n_fine = fine.contact_duration / fine_setup.dt;
        ASSERT_GT(n_steps, 100);  // the contact is resolved at all (the bias bound assumes it)
        const double e = res.normal_restitution;
        EXPECT_NEAR(e, fine.normal_restitution, 0.4 / n_steps + 0.4 / n_fine);
        // The law's e, where it is known independently: [lo, hi] (a point when lo = hi).
        double lo = 0.5, hi = 0.5;
        if (brill && angle == 0) lo = hi = wall ? 0.297870 : 0.261994;
        if (brill && angle == 45) lo = 0.297870, hi = 0.325613;  // the wall; the pair is skipped below
        if (wall || angle == 0) {
          EXPECT_GE(e, lo - 0.4 / n_steps);
          EXPECT_LE(e, hi + 0.4 / n_steps);
          EXPECT_GE(fine.normal_restitution, lo - 0.4 / n_fine);
          EXPECT_LE(fine.normal_restitution, hi + 0.4 / n_fine);
        }
        // No energy made: translation (along and across the initial normal) and spin after, per
        // sphere, against (speed/2)^2 per sphere of the pair, speed^2 for the wall.
        const double th = angle * M_PI / 180.0, v_share = wall ? s.speed : 0.5 * s.speed;
        const double vn_after = e * v_share * std::cos(th), vt_after = res.tangential_velocity_after;
        const double spin = 0.4 * r * r * res.angular_velocity_after * res.angular_velocity_after;
        EXPECT_LT(vn_after * vn_after + vt_after * vt_after + spin, v_share * v_share);
        // Elastic Hertz peak at v_n (§1a): xi_max = (15 m* v_n^2 / (16 Y* sqrt(R*)))^(2/5), with
        // Y* = Y/(2(1 - nu^2)) for either target (the wall is of the same material). Damping
        // only lowers it.
        const double vn = s.speed * std::cos(th);
        const double m_eff = wall ? mass : 0.5 * mass, r_eff = wall ? r : 0.5 * r;
        const double y_star = m.young_modulus / (2 * (1 - m.poisson_ratio * m.poisson_ratio));
        const double xi_el = std::pow(15 * m_eff * vn * vn / (16 * y_star * std::sqrt(r_eff)), 0.4);
        EXPECT_GT(res.max_overlap, 0.0);
        EXPECT_LT(res.max_overlap, xi_el);
        EXPECT_TRUE(std::isfinite(res.angular_velocity_after));
      }
}

TEST(Stress, DenseNarrowPipeHoldsWithoutBlowingUp) {
  // phi = 0.45 at D/d = 3 (near jamming): 40,000 steps, grains stay inside, overlaps bounded.
  const Scene s = scene_from_json(Json::parse(R"({"volume_fraction":0.45,"pipe":{"length":0.05,"aspect_ratio":3}})"));
  auto e = fresh(s);
  e->advance(40000);
  expect_sane(*e, 0.02);
}
