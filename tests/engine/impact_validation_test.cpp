// Head-on impact validation of the two contact laws through the engine's own two-body harness
// (simulate_impact: the engine's contact laws + its velocity Verlet), against the independent
// reference numbers of the contact reference notes (docs/validation.md; §1a-§1d and its appendix,
// produced by scripts/normal_impact.py and scripts/verlet_dt.py; solve_ivp DOP853, rtol 1e-12).
//
// Material: the paper's (Table I): rho = 2650 kg/m^3, d = 2.4 mm, Y = 1e8 Pa, nu = 0.24.
// pp = two identical spheres (R* = R/2, m* = m/2); pw = sphere against a flat wall of the same
// material (R* = R, m* = m, E* = Y/(2(1-nu^2)) as for the pair), the harness' wall convention.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/impact.hpp"
#include "engine/material.hpp"

using namespace pipeflow;

namespace {

constexpr double kDiameter = 0.0024, kDensity = 2650.0, kYoung = 1e8, kPoisson = 0.24;

Material paper_material(double restitution, double restitution_speed = 0.15) {
  Material m;
  m.young_modulus = kYoung;
  m.poisson_ratio = kPoisson;
  m.friction = 0.0;  // head-on: no tangential motion; friction off keeps the law purely normal
  m.restitution = restitution;
  m.restitution_speed = restitution_speed;
  return m;
}

ImpactResult impact(ContactModel model, const Material& m, ImpactTarget target, double speed,
                    double dt, double a_n = -1, double phase = 0.5) {
  ImpactSetup s;
  s.model = model;
  s.material = m;
  s.diameter = kDiameter;
  s.density = kDensity;
  s.a_n = a_n;
  s.speed = speed;
  s.target = target;
  s.dt = dt;
  s.phase = phase;
  return simulate_impact(s);
}

/// Effective quantities of §1a, computed here from the material constants (not with hertz_k).
struct Pair {
  double r_star, m_star, e_star;
};
Pair pair_of(ImpactTarget target) {
  const double r = 0.5 * kDiameter;
  const double m = kDensity * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_star = kYoung / (2.0 * (1.0 - kPoisson * kPoisson));
  return target == ImpactTarget::Sphere ? Pair{0.5 * r, 0.5 * m, e_star} : Pair{r, m, e_star};
}

struct HertzPeak {
  double xi_max, f_max, t_c;
};
/// §1a closed form: xi_max = (5 m* v^2 / (4k))^{2/5}, F_max = k xi_max^{3/2},
/// t_c = 2 xi_max / v * sqrt(pi) Gamma(7/5) / Gamma(9/10)  (= 2.943275 xi_max / v).
HertzPeak hertz_closed_form(const Pair& p, double v) {
  const double k = 4.0 / 3.0 * p.e_star * std::sqrt(p.r_star);
  const double xi = std::pow(5.0 * p.m_star * v * v / (4.0 * k), 0.4);
  const double tc = 2.0 * xi / v * std::sqrt(M_PI) * std::tgamma(1.4) / std::tgamma(0.9);
  return {xi, k * xi * std::sqrt(xi), tc};
}

double rel(double x, double ref) { return x / ref - 1.0; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1. Elastic Hertz (e = 1): both laws reduce to F = k xi^{3/2} (liggghts-hertz with e = 1 has
//    beta = 0; brilliantov with A_n = 0). Compared with the §1a table and closed form.
TEST(ElasticHertzImpact, MatchesClosedFormForPairAndWall) {
  struct Row {
    ImpactTarget target;
    double v, xi_max, t_c, f_max;  // reference notes §1a table (5 significant digits)
  };
  const std::vector<Row> rows = {
      {ImpactTarget::Sphere, 0.1, 5.4451e-06, 1.6026e-04, 2.2017e-02},
      {ImpactTarget::Sphere, 1.0, 3.4356e-05, 1.0112e-04, 3.4894e-01},
      {ImpactTarget::Sphere, 5.0, 1.2450e-04, 7.3289e-05, 2.4072e+00},
      {ImpactTarget::Wall, 0.1, 6.2547e-06, 1.8409e-04, 3.8334e-02},
      {ImpactTarget::Wall, 1.0, 3.9465e-05, 1.1616e-04, 6.0755e-01},
      {ImpactTarget::Wall, 5.0, 1.4302e-04, 8.4187e-05, 4.1912e+00},
  };
  // dt = 5e-8 s gives N = t_c/dt = 1466...3682 steps per contact.
  const double dt = 5e-8;
  for (const ContactModel model : {ContactModel::LiggghtsHertz, ContactModel::Brilliantov}) {
    for (const Row& row : rows) {
      SCOPED_TRACE(testing::Message() << (model == ContactModel::Brilliantov ? "brilliantov" : "liggghts-hertz")
                                      << (row.target == ImpactTarget::Sphere ? " pp" : " pw") << " v=" << row.v);
      const ImpactResult r = impact(model, paper_material(1.0), row.target, row.v, dt, /*a_n=*/0.0);
      const HertzPeak exact = hertz_closed_form(pair_of(row.target), row.v);
      // The closed form against the rounded table: the table is that formula to 5 digits.
      EXPECT_NEAR(rel(exact.xi_max, row.xi_max), 0, 1e-4);
      EXPECT_NEAR(rel(exact.f_max, row.f_max), 0, 1e-4);
      EXPECT_NEAR(rel(exact.t_c, row.t_c), 0, 1e-4);
      // Brief's requirement: within 0.5 % of the closed form.
      EXPECT_NEAR(rel(r.max_overlap, exact.xi_max), 0, 5e-3);
      EXPECT_NEAR(rel(r.max_normal_force, exact.f_max), 0, 5e-3);
      EXPECT_NEAR(rel(r.contact_duration, exact.t_c), 0, 5e-3);
      // What the integrator actually achieves: xi_max and F_max are sampled at step ends, off the
      // peak by <= dt/2 (relative error ~ (pi dt / t_c)^2 / 8 < 1e-6) plus an O(N^-2) Verlet
      // error, so 1e-5; t_c = steps x dt resolves the true duration only to one step.
      EXPECT_NEAR(rel(r.max_overlap, exact.xi_max), 0, 1e-5);
      EXPECT_NEAR(rel(r.max_normal_force, exact.f_max), 0, 1e-5);
      EXPECT_NEAR(r.contact_duration, exact.t_c, dt + 1e-5 * exact.t_c);
      // Energy conservation: §1d elastic Hertz max Verlet error ~0.7 N^-2.5 < 1e-7 here.
      EXPECT_NEAR(r.normal_restitution, 1.0, 1e-6);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Brilliantov viscoelastic e(v), A_n calibrated for e = 0.5 at v_ref = 0.15 m/s.
TEST(BrilliantovRestitution, SpeedDependenceMatchesOdeTable) {
  const Material m = paper_material(0.5, 0.15);
  const double a_n = brilliantov_dissipation(m, kDiameter, kDensity);
  // §1b "Choosing A_n" table, v_ref = 0.15: 2.137032e-05 s (7 digits).
  EXPECT_NEAR(rel(a_n, 2.137032e-05), 0, 1e-6);
  struct Row {
    double v, e;  // §1b "e(v), engine law, particle-particle", column v_ref = 0.15
  };
  const std::vector<Row> rows = {{0.01, 0.650260}, {0.05, 0.563503}, {0.15, 0.500000},
                                 {0.3, 0.459060},  {1.0, 0.388116},  {5.0, 0.297870}};
  for (const Row& row : rows) {
    SCOPED_TRACE(testing::Message() << "v=" << row.v);
    // At the engine's dt = 5e-7 s (N = t_c/dt = 131...508): the velocity-Verlet bias of this law
    // is first order and one-signed, e low by ~0.14/N (§1d, mean over phases; 1.2e-3 worst at
    // 5 m/s for e = 0.5). At high speed b = A_n (k/m*)^{2/5} v^{1/5} grows (b = 0.94 at 5 m/s)
    // and the measured bias reaches 0.33 %, so the brief's 0.5 % holds with margin, and the
    // result must never exceed the exact value (beyond round-off in the 6-digit table).
    const ImpactResult coarse = impact(ContactModel::Brilliantov, m, ImpactTarget::Sphere, row.v, 5e-7, a_n);
    EXPECT_NEAR(rel(coarse.normal_restitution, row.e), 0, 5e-3);
    EXPECT_LT(coarse.normal_restitution, row.e + 1e-6);
    // Ten times smaller dt: the first-order bias shrinks tenfold (<= 0.035 %), tolerance 0.05 %.
    const ImpactResult fine = impact(ContactModel::Brilliantov, m, ImpactTarget::Sphere, row.v, 5e-8, a_n);
    EXPECT_NEAR(rel(fine.normal_restitution, row.e), 0, 5e-4);
    EXPECT_GT(fine.normal_restitution, coarse.normal_restitution);  // converging from below
  }
}

TEST(BrilliantovRestitution, WallWithPairCalibratedDissipation) {
  // A_n calibrated on the PAIR for e = 0.5 at v_ref = 1 m/s (§1b: 1.462276e-05 s), used against
  // the same-material wall: b_wall = 0.8706 b_pp, so e is higher. Expected values: §1b text
  // (0.6647 / 0.5404 / 0.4458) = appendix "same A ... sphere-WALL" table (6 digits below).
  const Material m = paper_material(0.5, 1.0);
  const double a_n = brilliantov_dissipation(m, kDiameter, kDensity);
  EXPECT_NEAR(rel(a_n, 1.462276e-05), 0, 1e-6);
  struct Row {
    double v, e;
  };
  for (const Row& row : {Row{0.1, 0.664708}, Row{1.0, 0.540357}, Row{5.0, 0.445841}}) {
    SCOPED_TRACE(testing::Message() << "v=" << row.v);
    // dt = 5e-7: wall N = 168...368 steps; same first-order bias as above (< 0.3 % measured).
    const ImpactResult coarse = impact(ContactModel::Brilliantov, m, ImpactTarget::Wall, row.v, 5e-7, a_n);
    EXPECT_NEAR(rel(coarse.normal_restitution, row.e), 0, 5e-3);
    const ImpactResult fine = impact(ContactModel::Brilliantov, m, ImpactTarget::Wall, row.v, 5e-8, a_n);
    EXPECT_NEAR(rel(fine.normal_restitution, row.e), 0, 5e-4);
  }
}

// ---------------------------------------------------------------------------------------------
// 3. The calibration functions of material.hpp.
TEST(BrilliantovCalibration, RestitutionOfBMatchesTable) {
  struct Row {
    double b, e;  // appendix normal_impact.out (b), "e clamped (engine)", 8 digits
  };
  const std::vector<Row> rows = {
      {0.0, 1.00000000},   {0.001, 0.99827164}, {0.01, 0.98288329}, {0.02, 0.96614061},
      {0.05, 0.91813286},  {0.1, 0.84514381},   {0.15, 0.78011255}, {0.2, 0.72208544},
      {0.25, 0.67018704},  {0.3, 0.62364299},   {0.35, 0.58177922}, {0.4, 0.54401333},
      {0.45, 0.50984363},  {0.5, 0.47883827},   {0.6, 0.42488337},  {0.8, 0.34159700},
      {1.0, 0.28113103}};
  for (const Row& row : rows) {
    SCOPED_TRACE(testing::Message() << "b=" << row.b);
    // RK4 at h = 2e-5 with a linearly located force zero: error O(h^2) ~ 1e-9; table rounding 5e-9.
    // 1e-5 as the brief asks (catches any change of the clamp or the separation criterion: the
    // unclamped law differs by >= 4e-4 already at b = 0.05).
    EXPECT_NEAR(brilliantov_restitution_of_b(row.b), row.e, 1e-5);
  }
}

TEST(BrilliantovCalibration, BForHalfRestitution) {
  // §1b: b* = 0.4653606254 (clamped engine law; the unclamped law would give 0.4176617).
  EXPECT_NEAR(brilliantov_b_for_restitution(0.5), 0.4653606, 1e-6);
}

TEST(BrilliantovCalibration, DissipationMatchesAnTable) {
  struct Row {
    double v_ref, a_n;  // §1b "Choosing A_n" table (pp, e = 0.5), 7 significant digits
  };
  for (const Row& row : {Row{0.1, 2.317551e-05}, Row{0.15, 2.137032e-05}, Row{0.5, 1.679714e-05},
                         Row{1.0, 1.462276e-05}}) {
    SCOPED_TRACE(testing::Message() << "v_ref=" << row.v_ref);
    // A_n is proportional to b*, which the engine finds to ~1e-9 (RK4 + bisection); the table's
    // 7-digit rounding is <= 2.2e-7 relative. 2e-6 relative leaves room for the b* tolerance
    // of BForHalfRestitution (1e-6 absolute = 2.1e-6 relative).
    EXPECT_NEAR(rel(brilliantov_dissipation(paper_material(0.5, row.v_ref), kDiameter, kDensity), row.a_n), 0,
                2e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// 4. liggghts-hertz: e is speed independent and equals e_in (limitForce off), §1c.
TEST(LiggghtsHertzRestitution, ConstantAndEqualToInput) {
  for (const double e_in : {0.2, 0.5, 0.8, 0.98}) {
    for (const double v : {0.1, 1.0, 5.0}) {
      SCOPED_TRACE(testing::Message() << "e_in=" << e_in << " v=" << v);
      const Material m = paper_material(e_in);
      // dt = 1e-8 s: N = t_c/dt >= 7300 steps. The law itself gives e = e_in to 1e-11 (§1c); the
      // rest is the first-order, low-biased Verlet error, ~0.21/N relative for e = 0.5 (§1d,
      // mean over phases) and, measured here by halving dt, up to 1.6/N for e = 0.2 (heavier
      // damping), 0.035/N for e = 0.8: <= 2.2e-4 at this dt, tolerance 3e-4.
      const ImpactResult r = impact(ContactModel::LiggghtsHertz, m, ImpactTarget::Sphere, v, 1e-8);
      EXPECT_NEAR(rel(r.normal_restitution, e_in), 0, 3e-4);
      EXPECT_LT(r.normal_restitution, e_in * (1 + 1e-6));
      // Richardson extrapolation of the first-order error (same onset phase, dt and dt/2) removes
      // it: what is left (measured <= 1.3e-5) is the phase-dependent higher-order part.
      const ImpactResult r2 = impact(ContactModel::LiggghtsHertz, m, ImpactTarget::Sphere, v, 2e-8);
      EXPECT_NEAR(rel(2 * r.normal_restitution - r2.normal_restitution, e_in), 0, 3e-5);
    }
  }
}

TEST(LiggghtsHertzRestitution, ContactDurationRatio) {
  struct Row {
    double e_in, ratio;  // appendix (c): t_c / t_c,elastic, limitForce off (contact until xi = 0)
  };
  const std::vector<Row> rows = {{0.2, 1.29590}, {0.5, 1.09337}, {0.8, 1.02473}, {0.98, 1.00204}};
  // §1c: pp t_c for e = 0.5 at 0.1 / 1 / 5 m/s.
  const double tc_half[3] = {1.7523e-04, 1.1056e-04, 8.0132e-05};
  const double speeds[3] = {0.1, 1.0, 5.0};
  const double dt = 1e-8;  // durations are counted in steps: resolution dt = 0.5e-4 ... 1.4e-4 of t_c
  for (int i = 0; i < 3; ++i) {
    const double v = speeds[i];
    const ImpactResult el = impact(ContactModel::LiggghtsHertz, paper_material(1.0), ImpactTarget::Sphere, v, dt);
    for (const Row& row : rows) {
      SCOPED_TRACE(testing::Message() << "e_in=" << row.e_in << " v=" << v);
      const ImpactResult r = impact(ContactModel::LiggghtsHertz, paper_material(row.e_in), ImpactTarget::Sphere, v, dt);
      // Each duration is exact to one step, so the ratio to 2 dt/t_c,el, plus table rounding 5e-6.
      EXPECT_NEAR(r.contact_duration / el.contact_duration, row.ratio, 2 * dt / el.contact_duration + 1e-5);
      if (row.e_in == 0.5) {
        EXPECT_NEAR(r.contact_duration, tc_half[i], dt + 5e-5 * tc_half[i]);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Velocity-Verlet convergence of brilliantov e = 0.5 against verlet_dt.out (mean over phases).
TEST(VerletConvergence, BrilliantovFirstOrderMeanOverPhases) {
  // verlet_dt.py integrates the dimensionless law with b = b* (e = 0.5 at the impact speed),
  // N = s_c/h where s_c = 2.865353 (T0 units) is the contact time of the clamped law at b*
  // (normal_impact.py brill(b*, clamp=True)['s_c']), and averages over the 32 onset phases
  // (i + 0.5)/32, the particle starting phase*dt before touching - exactly ImpactSetup::phase.
  // Here: pp at v = v_ref = 0.15 m/s with the engine-calibrated A_n, so b = b*.
  const double v = 0.15, s_c = 2.865353281;
  const Pair p = pair_of(ImpactTarget::Sphere);
  const double k = 4.0 / 3.0 * p.e_star * std::sqrt(p.r_star);
  const double x0 = std::pow(p.m_star * v * v / k, 0.4), t0 = x0 / v;
  const Material m = paper_material(0.5, v);
  const double a_n = brilliantov_dissipation(m, kDiameter, kDensity);
  struct Row {
    int n;
    double mean_rel_err;  // verlet_dt.out, model=brill, "mean rel.err (32 phases)"
  };
  const std::vector<Row> rows = {{20, -6.628e-03}, {40, -3.384e-03}, {80, -1.707e-03},
                                 {160, -8.571e-04}, {320, -4.294e-04}, {640, -2.149e-04}};
  std::vector<double> errs;
  for (const Row& row : rows) {
    const double dt = s_c * t0 / row.n;
    double mean = 0;
    for (int i = 0; i < 32; ++i) {
      const ImpactResult r = impact(ContactModel::Brilliantov, m, ImpactTarget::Sphere, v, dt, a_n, (i + 0.5) / 32.0);
      mean += r.normal_restitution / 32.0;
    }
    const double err = rel(mean, 0.5);
    errs.push_back(err);
    SCOPED_TRACE(testing::Message() << "N=" << row.n << " mean rel err " << err);
    // Same integrator, law and phases as the script, so the agreement is limited only by the
    // table's 4 digits (<= 8e-5 of the error) and the engine's A_n (b* to ~1e-9): 0.3 % of the
    // error plus 1e-7. (Measured: agreement to the 4 printed digits at every N.)
    EXPECT_NEAR(err, row.mean_rel_err, 0.003 * std::fabs(row.mean_rel_err) + 1e-7);
  }
  // First order: halving dt halves the bias. The table's own orders (N 80 -> 160 -> 320 -> 640)
  // are 0.994 / 0.997 / 0.999; an O(dt^2) scheme would give 2.
  for (std::size_t i = 2; i + 1 < errs.size(); ++i) {
    const double order = std::log2(errs[i] / errs[i + 1]);
    EXPECT_NEAR(order, 1.0, 0.02) << "N=" << rows[i].n;
  }
  // §1d: "biased low by about 0.14/N" (mean over phases).
  EXPECT_NEAR(errs.back() * rows.back().n, -0.14, 0.01);
}
