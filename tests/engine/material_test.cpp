// Derived constants of the contact laws against the table of k of the contact reference notes
// (computed independently of the engine; docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"
#include "engine/impact.hpp"
#include "engine/material.hpp"

using namespace pipeflow;

TEST(Material, HertzStiffnessMatchesReferenceTable) {
  // Contact reference notes, header table: k_pp = 1.732803e6, k_pw (same material, R_eff = R) = 2.450553e6 N/m^1.5.
  Material m;
  EXPECT_NEAR(hertz_k(m, 0.6e-3), 1.732803e6, 1.0);
  EXPECT_NEAR(hertz_k(m, 1.2e-3), 2.450553e6, 1.0);
}

TEST(Material, BothLawsShareTheHertzStiffness) {
  // LIGGGHTS' 4/3 Y* sqrt(R*) with Y* = Y / (2 (1 - nu^2)) equals the paper's 2Y/(3(1-nu^2)) sqrt(R_eff).
  Material m;
  const ContactPair pp{0.6e-3, 9.590654e-6};
  EXPECT_DOUBLE_EQ(BrilliantovLaw::params(m, pp, 2e-5).k, LiggghtsHertzLaw::params(m, pp, 0).kn_coef);
}

TEST(Material, CalibratedDissipationOfTheDefaultScene) {
  // Contact reference notes §1b: A_n(v_ref = 0.15 m/s) = 2.137032e-05 s for e = 0.5, pp pair.
  Scene s = scene_from_json(Json::object());
  EXPECT_NEAR(scene_dissipation(s), 2.137032e-05, 2e-11);
}

TEST(ContactLaw, BrilliantovNormalForceIsRepulsiveOnly) {
  Material m;
  const auto p = BrilliantovLaw::params(m, {0.6e-3, 9.6e-6}, 2.137e-5);
  Vec3 spring = Vec3::Zero();
  const ContactKinematics separating{1e-6, -10.0, Vec3::UnitX(), Vec3::Zero()};
  EXPECT_EQ(BrilliantovLaw::evaluate<true>(p, separating, spring, 5e-7).fn, 0.0);
  const ContactKinematics still{1e-6, 0.0, Vec3::UnitX(), Vec3::Zero()};
  // F = k xi^{3/2} at rest.
  EXPECT_NEAR(BrilliantovLaw::evaluate<true>(p, still, spring, 5e-7).fn, p.k * 1e-9, 1e-15);
}

TEST(ContactLaw, FrictionCapResetsTheSpring) {
  // A large tangential velocity saturates the spring; the force then equals mu F_n exactly and
  // the stored spring equals the capped force (Eq. 4, reset rule).
  Material m;
  const auto p = BrilliantovLaw::params(m, {0.6e-3, 9.6e-6}, 2.137e-5);
  Vec3 spring = Vec3::Zero();
  const ContactKinematics c{2e-6, 0.0, Vec3::UnitX(), Vec3(0, 50.0, 0)};
  const ContactForce f = BrilliantovLaw::evaluate<true>(p, c, spring, 5e-7);
  EXPECT_NEAR(f.ft.norm(), m.friction * f.fn, 1e-15);
  EXPECT_LT(f.ft.y(), 0.0);  // opposes the sliding
  EXPECT_EQ(spring, f.ft);
}

TEST(ContactLaw, SpringIsRotatedIntoTheTangentPlane) {
  const Vec3 n = Vec3(1, 1, 0).normalized();
  const Vec3 h = to_vec3(rotate_into_tangent_plane(V3<double>{0.3, 0.4, 0.0}, to_v3(n)));
  EXPECT_NEAR(h.dot(n), 0.0, 1e-15);  // round-off of the projection, amplified by the rescale (x7 here)
  EXPECT_NEAR(h.norm(), 0.5, 1e-16);
}

TEST(Material, HertzContactTimeMatchesAnIntegratedElasticImpact) {
  // Independent reference: the impact harness integrating m_eff x'' = -k x^{3/2} with dt = 1e-9 s
  // (e = 1, no friction). The measured duration is resolved to one step, 1e-9 s of ~1e-4 s, so
  // the tolerance is 2e-8 s.
  Material m;
  const double r = 1.2e-3, mass = 2650 * 4.0 / 3.0 * kPi * r * r * r;
  for (double v : {0.15, 1.0, 5.0}) {
    ImpactSetup s;
    s.material = m;
    s.material.restitution = 1.0;
    s.material.friction = 0.0;
    s.speed = v;
    s.dt = 1e-9;
    const double measured = simulate_impact(s).contact_duration;
    EXPECT_NEAR(hertz_contact_time(hertz_k(m, 0.5 * r), 0.5 * mass, v), measured, 2e-8) << "v = " << v;
  }
}

TEST(Material, DissipationRootReproducesTheRestitution) {
  // Against the contact reference notes §1b, computed independently of the engine (solve_ivp DOP853,
  // rtol 1e-12): e(b) of the clamped law (its table, 8 decimals) and b* = 0.4653606254 for
  // e = 0.5. Tolerances: the table's rounding 5e-9 plus this code's error in e(b), O(h^2) with
  // h = 2e-5 (the separation located linearly within one RK4 step; material.cpp), 2 h^2 = 8e-10
  // (7.7e-10 at b*): 1e-8 in e. In b, that over |de/db| >= 0.39 on [0.01, 1] (the table's
  // smallest slope, between b = 0.5 and 1): 2e-8; b* to its 10 digits: 5e-11 plus 8e-10 over
  // |de/db(0.47)| = 0.65 (the table's slope between 0.4 and 0.5): 1.3e-9, so 2e-9.
  const struct {
    double b, e;
  } table[] = {{0.01, 0.98288329}, {0.05, 0.91813286}, {0.1, 0.84514381}, {0.2, 0.72208544},
               {0.3, 0.62364299}, {0.4, 0.54401333}, {0.5, 0.47883827}, {1.0, 0.28113103}};
  for (const auto& row : table) {
    EXPECT_NEAR(brilliantov_restitution_of_b(row.b), row.e, 1e-8) << "b = " << row.b;
    EXPECT_NEAR(brilliantov_b_for_restitution(row.e), row.b, 2e-8) << "e = " << row.e;
  }
  EXPECT_NEAR(brilliantov_b_for_restitution(0.5), 0.4653606254, 2e-9);
  // The root finder's round trip e(b(e)) = e, across the range of e a scene may ask for.
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.99})
    EXPECT_NEAR(brilliantov_restitution_of_b(brilliantov_b_for_restitution(e)), e, 1e-9) << "e = " << e;
  EXPECT_EQ(brilliantov_b_for_restitution(1.0), 0.0);
}

TEST(HertzOverlapRatio, IsTheLargestElasticOverlapPerDiameter) {
  // Contact reference notes §1a (elastic Hertz, Table I, d = 2.4 mm, v = 1 m/s): x_max = 3.4356e-5 m
  // for a grain pair and 3.9465e-5 m against the flat wall; x_max ~ v^(4/5). Per diameter: the
  // wall's 0.016444 governs a plain monodisperse pipe. Against a texture sphere of the grain's
  // size (R_eff = r/2 as for a pair, but m_eff = m): 2^(2/5) x the pair's, 0.018889 per diameter.
  const Scene plain = scene_from_json(Json::parse("{}"));
  EXPECT_NEAR(hertz_overlap_ratio_per_speed(plain), 3.9465e-5 / 0.0024, 1e-4 * 3.9465e-5 / 0.0024);
  const Scene helix = scene_from_json(Json::parse(R"({"pipe":{"texture":{"kind":"helix"}}})"));
  const double texture = 3.4356e-5 * std::pow(2.0, 0.4) / 0.0024;
  EXPECT_NEAR(hertz_overlap_ratio_per_speed(helix), texture, 1e-4 * texture);
  // Per (m/s)^(4/5): at 5 m/s the table's wall overlap 1.4302e-4 m.
  EXPECT_NEAR(hertz_overlap_ratio_per_speed(plain) * std::pow(5.0, 0.8), 1.4302e-4 / 0.0024, 2e-4 * 1.4302e-4 / 0.0024);
}
