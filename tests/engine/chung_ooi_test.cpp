// Chung & Ooi (2011) benchmark tests 1-7 ("Benchmark tests for verifying discrete element
// modelling codes at particle impact level", Granular Matter 13, 643-656) through the engine's
// two-body harness simulate_impact, against §2 of the project's contact reference notes
// (docs/validation.md says where they are) and the appendix outputs chung_ooi_normal.out /
// chung_ooi_oblique.out of its scripts, and Test 4 also against tests/engine/chung_ooi_reference.py.
//
// Conventions of the harness (engine/impact.hpp): sphere target = identical sphere (both move,
// +-V/2; `speed` is the relative speed); wall target = flat wall of the sphere's material with
// R* = r, m* = m. A RIGID plane (as in Chung & Ooi) is emulated the LIGGGHTS-PFM way, by doubling
// Young's modulus: E* = E/(1-nu^2), G* = G/(2-nu) (G follows E). Spin: v_c = v_t + r W.
//
// Time step: Chung & Ooi's materials are stiff and their contact times short (6 us ... 0.8 ms), so
// every test takes dt as a fixed small fraction of ITS OWN Hertz contact time (t_c/2000 ...
// t_c/20000): the comparisons then measure the contact law, not the integrator. The residual
// integrator error at that dt is stated with each tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/impact.hpp"
#include "engine/material.hpp"

using namespace pipeflow;

namespace {

struct Solid {
  const char* name;
  double young, poisson, density;
};
// §2 table (materials as in the LIGGGHTS-PFM / Yade / Kratos implementations of the benchmark).
constexpr Solid kGlass{"glass", 4.8e10, 0.20, 2800};
constexpr Solid kLimestone{"limestone", 2.0e10, 0.25, 2500};
constexpr Solid kAlAlloyT2{"Al alloy", 7.0e10, 0.30, 2699};  // Test 2
constexpr Solid kMgAlloy{"Mg alloy", 4.0e10, 0.35, 1800};
constexpr Solid kAlOxide{"Al oxide", 3.8e11, 0.23, 4000};
constexpr Solid kCastIron{"cast iron", 1.0e11, 0.25, 7000};
constexpr Solid kSteel{"steel", 2.08e11, 0.30, 7850};
constexpr Solid kPolyethylene{"polyethylene", 1.0e9, 0.40, 1400};
constexpr Solid kAlAlloy{"Al alloy", 7.0e10, 0.33, 2700};  // Tests 4, 6, 7
constexpr Solid kNylon{"nylon", 2.5e9, 0.40, 1000};
constexpr Solid kCopper{"copper", 1.2e11, 0.35, 8900};

/// restitution_speed only matters for brilliantov with a_n < 0 (calibration on a pair).
Material material(const Solid& s, bool rigid_plane, double mu, double e, double v_ref = 1.0) {
  Material m;
  m.young_modulus = rigid_plane ? 2.0 * s.young : s.young;
  m.poisson_ratio = s.poisson;
  m.friction = mu;
  m.restitution = e;
  m.restitution_speed = v_ref;
  return m;
}

double sphere_mass(const Solid& s, double r) { return s.density * 4.0 / 3.0 * M_PI * r * r * r; }

struct HertzPeak {
  double xi_max, f_max, t_c;
};
/// Elastic Hertz closed form (§1a) of the benchmark geometry: pair of identical spheres
/// (E* = E/(2(1-nu^2)), R* = R/2, m* = m/2) or sphere on a rigid plane (E* = E/(1-nu^2), R, m).
HertzPeak hertz(const Solid& s, double r, double v, bool pair) {
  const double m = sphere_mass(s, r);
  const double e_star = s.young / ((pair ? 2.0 : 1.0) * (1.0 - s.poisson * s.poisson));
  const double r_star = pair ? 0.5 * r : r, m_star = pair ? 0.5 * m : m;
  const double k = 4.0 / 3.0 * e_star * std::sqrt(r_star);
  const double xi = std::pow(5.0 * m_star * v * v / (4.0 * k), 0.4);
  const double tc = 2.0 * xi / v * std::sqrt(M_PI) * std::tgamma(1.4) / std::tgamma(0.9);
  return {xi, k * xi * std::sqrt(xi), tc};
}

ImpactSetup setup(ContactModel model, const Material& m, const Solid& s, double r, ImpactTarget target,
                  double speed, double dt) {
  ImpactSetup st;
  st.model = model;
  st.material = m;
  st.diameter = 2.0 * r;
  st.density = s.density;
  st.speed = speed;
  st.target = target;
  st.dt = dt;
  st.a_n = model == ContactModel::Brilliantov && m.restitution >= 1.0 ? 0.0 : -1.0;
  return st;
}

const char* name_of(ContactModel model) {
  return model == ContactModel::Brilliantov ? "brilliantov" : "liggghts-hertz";
}

/// Elastic normal impact (Tests 1-3): the engine against chung_ooi_normal.out (xi_max [um],
/// F_max [kN], t_c [us], printed to 2 / 4 / 2 decimals) and against the closed form.
struct NormalRow {
  Solid solid;
  double r, v;
  bool pair;
  double xi_um, f_kn, tc_us;
};
void check_elastic_normal(const NormalRow& row, ContactModel model) {
  SCOPED_TRACE(testing::Message() << row.solid.name << " " << name_of(model));
  const HertzPeak exact = hertz(row.solid, row.r, row.v, row.pair);
  // The reference table is this closed form, rounded: half a unit of its last digit.
  EXPECT_NEAR(exact.xi_max * 1e6, row.xi_um, 0.005);
  EXPECT_NEAR(exact.f_max * 1e-3, row.f_kn, 0.00005);
  EXPECT_NEAR(exact.t_c * 1e6, row.tc_us, 0.005);
  // dt = t_c/2000: Verlet error of elastic Hertz ~0.7 N^-2.5 (§1d) ~ 4e-9, peak sampling error
  // ~ (pi/N)^2/8 ~ 3e-7, so xi_max and F_max to 1e-5 of the closed form; the duration is
  // counted in steps (exact to one dt).
  const double dt = exact.t_c / 2000;
  const ImpactResult r = simulate_impact(setup(model, material(row.solid, !row.pair, 0.0, 1.0), row.solid, row.r,
                                               row.pair ? ImpactTarget::Sphere : ImpactTarget::Wall, row.v, dt));
  EXPECT_NEAR(r.max_overlap / exact.xi_max - 1, 0, 1e-5);
  EXPECT_NEAR(r.max_normal_force / exact.f_max - 1, 0, 1e-5);
  EXPECT_NEAR(r.contact_duration, exact.t_c, dt);
  EXPECT_NEAR(r.max_overlap * 1e6, row.xi_um, 0.005 + 1e-5 * row.xi_um);
  EXPECT_NEAR(r.max_normal_force * 1e-3, row.f_kn, 0.00005 + 1e-5 * row.f_kn);
  EXPECT_NEAR(r.contact_duration * 1e6, row.tc_us, 0.005 + dt * 1e6);
  EXPECT_NEAR(r.normal_restitution, 1.0, 1e-7);  // elastic: energy conserved
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Test 1: elastic normal impact of two identical spheres, R = 10 mm, +-10 m/s (20 m/s relative).
// Elastic Hertz: liggghts-hertz with e = 1 (beta = 0) and brilliantov with A_n = 0 are the same
// law, so both are checked. mu = 0.35 in the paper is irrelevant head-on (no tangential motion).
TEST(ChungOoi, Test1ElasticSpherePair) {
  for (const ContactModel model : {ContactModel::LiggghtsHertz, ContactModel::Brilliantov}) {
    check_elastic_normal({kGlass, 0.010, 20.0, true, 274.11, 10.6969, 40.34}, model);
    check_elastic_normal({kLimestone, 0.010, 20.0, true, 368.30, 7.1082, 54.20}, model);
  }
}

// Test 2: elastic normal impact of a sphere on a rigid plane, R = 0.1 m, 0.2 m/s.
TEST(ChungOoi, Test2ElasticSphereOnRigidPlane) {
  for (const ContactModel model : {ContactModel::LiggghtsHertz, ContactModel::Brilliantov}) {
    check_elastic_normal({kAlAlloyT2, 0.1, 0.2, false, 49.72, 11.3699, 731.66}, model);
    check_elastic_normal({kMgAlloy, 0.1, 0.2, false, 52.12, 7.2327, 767.07}, model);
  }
}

// Test 3: normal impact on a rigid plane with different restitution, R = 2.5 mm, 3.9 m/s.
TEST(ChungOoi, Test3ElasticNumbers) {
  check_elastic_normal({kAlOxide, 0.0025, 3.9, false, 8.09, 0.6154, 6.10}, ContactModel::LiggghtsHertz);
  check_elastic_normal({kCastIron, 0.0025, 3.9, false, 17.19, 0.5068, 12.97}, ContactModel::LiggghtsHertz);
}

TEST(ChungOoi, Test3RestitutionOutEqualsIn) {
  // §1c: LIGGGHTS `model hertz` with limitForce off (the engine's liggghts-hertz) is a damped
  // Hertz oscillator whose restitution is exactly e_in for every e_in and speed (1e-11).
  // dt = t_c/10000 (t_c of elastic Hertz; the damped contact is longer, N = 10000 ... 15000).
  // The remaining Verlet bias is first order and low: measured by halving dt it is 3.7/N for
  // e = 0.1, 1.5/N for 0.2, 0.27/N for 0.5 (cf. §1d), < 0.04/N above 0.8: <= 2.5e-4 here, so the
  // tolerance is 4e-4 relative.
  for (const Solid& solid : {kAlOxide, kCastIron}) {
    const HertzPeak el = hertz(solid, 0.0025, 3.9, false);
    for (int i = 1; i <= 10; ++i) {
      const double e_in = 0.1 * i;
      SCOPED_TRACE(testing::Message() << solid.name << " e_in=" << e_in);
      const ImpactResult r = simulate_impact(setup(ContactModel::LiggghtsHertz, material(solid, true, 0.0, e_in),
                                                   solid, 0.0025, ImpactTarget::Wall, 3.9, el.t_c / 10000));
      EXPECT_NEAR(r.normal_restitution / e_in - 1, 0, 4e-4);
      EXPECT_LT(r.normal_restitution, e_in * (1 + 1e-7));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Test 4: oblique impact of an Al oxide sphere on a rigid plane, |v| = 3.9 m/s, theta = 5...85 deg
// from the normal, no spin, mu = 0.092, e = 0.98, model liggghts-hertz (LIGGGHTS hertz +
// tangential history, as in the LIGGGHTS-PFM and Yade scripts).
//
// Reference: tests/engine/chung_ooi_reference.py, an integration of the two contact-point
// equations of this law written independently of the engine (standard library only): the rows
// below are its output at N = 10000/20000 steps per contact (Richardson-extrapolated) digit for
// digit; its estimates at N = 10000, 20000 and 40000 differ by up to 2e-6 in e_t, 0.003 rad/s and
// 0.00013 deg (stick-slip jitter), well inside the tolerances. `python3 tests/engine/chung_ooi_reference.py
// --check tests/engine/chung_ooi_test.cpp` (ctest chung_ooi_reference) compares this table with
// it. Its tangential spring is damped with gamma_t = 2 sqrt(5/6)|beta| sqrt(k_t m*), m* = m for the
// wall, as LIGGGHTS (src/normal_model_hertz.h: gammat = -2 sqrtFiveOverSix betaeff sqrt(St meff))
// does; the reference notes' §2 (its "Test 4 reference", corrected 17 Dec 2026 to this damping)
// prints the same values to its fewer digits (before the correction it used m_t = 2m/7 and
// differed below 30 deg by up to 2.0e-3 in e_t, 1.7 rad/s and 0.09 deg).
TEST(ChungOoi, Test4ObliqueImpactOnRigidPlane) {
  struct Row {
    double theta, e_t, omega, angle;  // e_t = v_t'/v_t, omega' [rad/s], rebound angle at the contact point [deg]
  };
  const std::vector<Row> rows = {
      {5, 0.95091, -16.69, 4.229},    {10, 0.70236, -201.57, -0.430}, {15, 0.63346, -369.98, -4.423},
      {20, 0.62269, -503.29, -6.790}, {25, 0.63973, -593.80, -7.078}, {30, 0.68448, -615.26, -3.517},
      {35, 0.73980, -582.05, 3.651},  {40, 0.78287, -544.30, 11.615}, {45, 0.81781, -502.43, 20.291},
      {50, 0.84713, -456.72, 29.484}, {60, 0.89481, -355.27, 48.156}, {70, 0.93369, -243.02, 65.085},
      {80, 0.96788, -123.38, 78.983}, {85, 0.98406, -61.93, 84.811}};
  const double r = 0.0025, v = 3.9, mu = 0.092, e = 0.98;
  for (const Row& row : rows) {
    SCOPED_TRACE(testing::Message() << "theta=" << row.theta);
    const double vn = v * std::cos(row.theta * M_PI / 180.0);
    // dt = t_c(v_n)/4000. The stick-slip switching makes the converged values jitter with dt and
    // onset phase by <= 2e-5 in e_t, 0.015 rad/s and 0.001 deg (measured, N = 1000...4000);
    // with the reference's 5-digit rounding: tolerances 5e-5, 0.05 rad/s, 0.005 deg.
    ImpactSetup s = setup(ContactModel::LiggghtsHertz, material(kAlOxide, true, mu, e), kAlOxide, r,
                          ImpactTarget::Wall, v, hertz(kAlOxide, r, vn, false).t_c / 4000);
    s.angle_deg = row.theta;
    const ImpactResult res = simulate_impact(s);
    EXPECT_NEAR(res.normal_restitution, e, 1e-5);  // N >= 4000: Verlet bias ~0.003/N (§1c/d)
    EXPECT_NEAR(res.tangential_restitution, row.e_t, 5e-5);
    EXPECT_NEAR(res.angular_velocity_after, row.omega, 0.05);
    EXPECT_NEAR(res.rebound_angle_deg, row.angle, 0.005);

    const double e_n = res.normal_restitution, tan_th = std::tan(row.theta * M_PI / 180.0);
    if (tan_th >= 3.5 * mu * (1 + e_n)) {
      // Rigid-body gross sliding (§2): e_t = 1 - mu(1+e_n)/tan(theta), R w' = -2.5 mu (1+e_n) v_n.
      // Not exact for this law: LIGGGHTS' friction cap mu|F_n| keeps acting in the attractive
      // tail (§1c caveat), which for e = 0.98 adds <= 5e-5 to 1 - e_t (§2 table, last columns)
      // and <= 2e-4 relative to omega'.
      EXPECT_NEAR(res.tangential_restitution, 1 - mu * (1 + e_n) / tan_th, 1e-4);
      EXPECT_NEAR(res.angular_velocity_after * r / (-2.5 * mu * (1 + e_n) * vn), 1.0, 3e-4);
    }
  }
  // §2 table as printed (corrected 17 Dec 2026; before, only theta >= 30 deg agreed), to its
  // rounding (e_t 5 decimals, omega' 1 decimal, angle 2 decimals) plus the jitter above.
  for (const Row& row : std::vector<Row>{{5, 0.95091, -16.7, 4.23}, {10, 0.70236, -201.6, -0.43},
                                         {20, 0.62269, -503.3, -6.79},
                                         {30, 0.68448, -615.3, -3.52}, {40, 0.78287, -544.3, 11.62},
                                         {60, 0.89481, -355.3, 48.16}, {85, 0.98406, -61.9, 84.81}}) {
    SCOPED_TRACE(testing::Message() << "reference notes' table, theta=" << row.theta);
    const double vn = v * std::cos(row.theta * M_PI / 180.0);
    ImpactSetup s = setup(ContactModel::LiggghtsHertz, material(kAlOxide, true, mu, e), kAlOxide, r,
                          ImpactTarget::Wall, v, hertz(kAlOxide, r, vn, false).t_c / 4000);
    s.angle_deg = row.theta;
    const ImpactResult res = simulate_impact(s);
    EXPECT_NEAR(res.tangential_restitution, row.e_t, 5e-5);
    EXPECT_NEAR(res.angular_velocity_after, row.omega, 0.1);
    EXPECT_NEAR(res.rebound_angle_deg, row.angle, 0.01);
  }
}

TEST(ChungOoi, Test4AgainstPaperCurvesCoarsely) {
  // Kratos `paper_data` digitised from Chung & Ooi's figures (§2 Test 4 table): e_t
  // (benchmark4_graph1_ref.dat) and rebound angle (benchmark4_graph3.dat). Those curves come from
  // other codes and tangential laws (and digitising), and differ from the LIGGGHTS law by up to
  // 0.015 in e_t and 1.1 deg in the microslip range theta <= 25; this is only a guard against gross
  // errors (sign of the spin, friction law): 0.02 and 1.5 deg.
  struct Row {
    double theta, e_t, angle;
  };
  const double r = 0.0025, v = 3.9;
  for (const Row& row : {Row{5, 0.948, 3.76}, Row{10, 0.687, -1.56}, Row{15, 0.624, -5.54}, Row{20, 0.616, -7.54},
                         Row{25, 0.634, -7.54}, Row{30, 0.684, -3.55}, Row{40, 0.781, 11.57}, Row{60, 0.893, 47.79},
                         Row{85, 0.983, 84.52}}) {
    SCOPED_TRACE(testing::Message() << "theta=" << row.theta);
    const double vn = v * std::cos(row.theta * M_PI / 180.0);
    ImpactSetup s = setup(ContactModel::LiggghtsHertz, material(kAlOxide, true, 0.092, 0.98), kAlOxide, r,
                          ImpactTarget::Wall, v, hertz(kAlOxide, r, vn, false).t_c / 2000);
    s.angle_deg = row.theta;
    const ImpactResult res = simulate_impact(s);
    EXPECT_NEAR(res.tangential_restitution, row.e_t, 0.02);
    EXPECT_NEAR(res.rebound_angle_deg, row.angle, 1.5);
  }
}

TEST(ChungOoi, Test4GrossSlidingLimitIsExactForBrilliantov) {
  // The engine's own law (brilliantov: repulsive-only normal force, friction capped at mu F_n at
  // every step) in gross sliding: the tangential impulse is exactly mu times the normal impulse,
  // step by step, so e_t = 1 - mu(1+e_n)/tan(theta) and R w' = -2.5 mu (1+e_n) v_n hold to
  // round-off whatever e_n is. A_n calibrated for e = 0.98 on an Al oxide pair at 3.9 m/s.
  const double r = 0.0025, v = 3.9, mu = 0.092;
  const Material m = material(kAlOxide, true, mu, 0.98, v);
  const double a_n = brilliantov_dissipation(m, 2 * r, kAlOxide.density);
  for (const double theta : {40.0, 50.0, 60.0, 70.0, 85.0}) {
    SCOPED_TRACE(testing::Message() << "theta=" << theta);
    const double vn = v * std::cos(theta * M_PI / 180.0), tan_th = std::tan(theta * M_PI / 180.0);
    ImpactSetup s = setup(ContactModel::Brilliantov, m, kAlOxide, r, ImpactTarget::Wall, v,
                          hertz(kAlOxide, r, vn, false).t_c / 2000);
    s.a_n = a_n;
    s.angle_deg = theta;
    const ImpactResult res = simulate_impact(s);
    const double e_n = res.normal_restitution;
    EXPECT_GT(e_n, 0.95);
    EXPECT_LT(e_n, 1.0);
    EXPECT_NEAR(res.tangential_restitution, 1 - mu * (1 + e_n) / tan_th, 1e-9);
    EXPECT_NEAR(res.angular_velocity_after * r, -2.5 * mu * (1 + e_n) * vn, 1e-9 * vn);
  }
}

// ---------------------------------------------------------------------------------------------
// Test 5: oblique impact on a rigid plane at constant v_n = 5 m/s, v_t = 0.1 ... 21 m/s,
// R = 10 um, mu = 0.3, e = 1: v'_c/(mu v'_n) and R w'/(mu v_n) against v_t/(mu v_n).
// Elastic (e = 1), so liggghts-hertz has no damping at all (beta = 0) and brilliantov has
// A_n = A_t = 0: the two differ only by the tangential spring (total displacement vs
// incremental Mindlin), which changes the microslip region by up to 0.25 (§2).
namespace {
struct T5Row {
  double vt, vc_norm, rw_norm;  // v_t [m/s], v'_c/(mu v'_n), R w'/(mu v_n) (4 decimals)
};
void check_test5(const Solid& solid, ContactModel model, const std::vector<T5Row>& rows) {
  const double r = 1e-5, vn = 5.0, mu = 0.3;
  // dt = t_c/20000 (t_c = 38 ns for steel): the microslip values converge to first order with
  // stick-slip jitter; measured at this N, |error| <= 1e-4 (brilliantov, incremental spring) and
  // <= 3e-5 (liggghts-hertz). Tolerance 2e-4 plus the table's rounding 5e-5.
  const double dt = hertz(solid, r, vn, false).t_c / 20000;
  for (const T5Row& row : rows) {
    SCOPED_TRACE(testing::Message() << solid.name << " " << name_of(model) << " v_t=" << row.vt);
    ImpactSetup s = setup(model, material(solid, true, mu, 1.0), solid, r, ImpactTarget::Wall, std::hypot(vn, row.vt), dt);
    s.angle_deg = std::atan2(row.vt, vn) * 180.0 / M_PI;
    const ImpactResult res = simulate_impact(s);
    const double e_n = res.normal_restitution;
    EXPECT_NEAR(e_n, 1.0, 1e-7);
    EXPECT_NEAR(res.contact_point_velocity_after / (mu * e_n * vn), row.vc_norm, 2.5e-4);
    EXPECT_NEAR(res.angular_velocity_after * r / (mu * vn), row.rw_norm, 2.5e-4);
    const double x = row.vt / (mu * vn);
    if (x >= 8) {
      // Gross sliding throughout the contact (both laws here: e = 1 means F_n >= 0 always, so
      // the cap mu|F_n| = mu F_n): J_t = mu J_n exactly, step by step. Then
      // v'_c = v_t - 3.5 mu (1+e_n) v_n and R w' = -2.5 mu (1+e_n) v_n to round-off; with e_n = 1
      // these are the sliding limits "incident - 7" and "-5" of §2.
      EXPECT_NEAR(res.contact_point_velocity_after, row.vt - 3.5 * mu * (1 + e_n) * vn, 1e-9 * row.vt);
      EXPECT_NEAR(res.angular_velocity_after * r, -2.5 * mu * (1 + e_n) * vn, 1e-9 * vn);
      EXPECT_NEAR(res.contact_point_velocity_after / (mu * e_n * vn), x - 7, 1e-5);
      EXPECT_NEAR(res.angular_velocity_after * r / (mu * vn), -5, 1e-5);
    }
  }
}
}  // namespace

TEST(ChungOoi, Test5BrilliantovIncrementalSpring) {
  // chung_ooi_oblique.out, "Test 5, steel ... model=engine" (incremental Mindlin spring
  // k_t = 8 G* sqrt(R* xi), no dashpot since A_n = 0): the law the engine's brilliantov runs.
  check_test5(kSteel, ContactModel::Brilliantov,
              {{0.1, 0.0605, -0.0044},  {0.3, 0.1699, -0.0215},  {0.45, 0.2428, -0.0409}, {0.6, 0.3076, -0.0660},
               {0.9, 0.4106, -0.1353},  {1.2, 0.4759, -0.2315},  {1.5, 0.5035, -0.3547},  {1.8, 0.4970, -0.5021},
               {2.25, 0.3133, -0.8476}, {2.7, 0.0249, -1.2679},  {3.0, -0.1756, -1.5540}, {3.75, -0.6468, -2.2477},
               {4.5, -1.0430, -2.8878}, {5.25, -1.3500, -3.4643}, {6.0, -1.5599, -3.9714}, {7.5, -1.6358, -4.7398},
               {9.0, -1.0000, -5.0000}, {12.0, 1.0000, -5.0000}, {15.0, 3.0000, -5.0000}, {18.0, 5.0000, -5.0000},
               {21.0, 7.0000, -5.0000}});
}

TEST(ChungOoi, Test5LiggghtsHistorySpring) {
  // chung_ooi_oblique.out, "Test 5, steel / polyethylene ... model=lig_hist" (total-displacement
  // history spring; e = 1 so the tangential damping question of Test 4 does not arise).
  check_test5(kSteel, ContactModel::LiggghtsHertz,
              {{0.1, 0.0637, -0.0022},  {0.3, 0.1909, -0.0065},  {0.45, 0.2861, -0.0099}, {0.6, 0.3811, -0.0135},
               {0.9, 0.5672, -0.0234},  {1.2, 0.7210, -0.0564},  {1.5, 0.6668, -0.2380},  {1.8, 0.4970, -0.5021},
               {2.25, 0.1994, -0.9290}, {2.7, -0.0934, -1.3524}, {3.0, -0.2763, -1.6259}, {3.75, -0.6793, -2.2710},
               {4.5, -1.0013, -2.8581}, {5.25, -1.2414, -3.3867}, {6.0, -1.3980, -3.8557}, {7.5, -1.4356, -4.5969},
               {9.0, -0.9814, -4.9867}, {12.0, 1.0000, -5.0000}, {15.0, 3.0000, -5.0000}, {18.0, 5.0000, -5.0000},
               {21.0, 7.0000, -5.0000}});
  check_test5(kPolyethylene, ContactModel::LiggghtsHertz,
              {{0.1, 0.0536, -0.0093},  {0.3, 0.1598, -0.0287},  {0.45, 0.2374, -0.0447}, {0.6, 0.3118, -0.0630},
               {0.9, 0.4405, -0.1139},  {1.2, 0.5173, -0.2019},  {1.5, 0.4767, -0.3738},  {1.8, 0.3061, -0.6385},
               {2.25, 0.0077, -1.0659}, {2.7, -0.2839, -1.4885}, {3.0, -0.4649, -1.7607}, {3.75, -0.8602, -2.4001},
               {4.5, -1.1701, -2.9786}, {5.25, -1.3944, -3.4960}, {6.0, -1.5315, -3.9511}, {7.5, -1.5185, -4.6561},
               {9.0, -0.9939, -4.9957}, {12.0, 1.0000, -5.0000}, {15.0, 3.0000, -5.0000}, {18.0, 5.0000, -5.0000},
               {21.0, 7.0000, -5.0000}});
}

// ---------------------------------------------------------------------------------------------
// Test 6: a spinning sphere (no translation along the plane) hits a rigid plane, v_n = 0.2 m/s,
// w0 = 0.175 ... 21 rad/s, R = 0.1 m, mu = 0.4, e = 0.5, liggghts-hertz.
// beta = -v'_c/v_c with v_c = R w0, against x = 3.5 mu (1+e) v_n/(R w0).
//
// Reference: chung_ooi_oblique.py test6 with gamma_t from m* = m, as in LIGGGHTS and the engine
// (the correction of the reference notes of 17 Dec 2026, whose regenerated appendix prints these
// values, e.g. beta = -0.03134 at w0 = 0.175 and -0.76578 at w0 = 21 for the Al alloy; the table
// before it, computed with m_t = 2m/7, had -0.10800 and -0.77565). Corrected table (N = 20000/40000,
// Richardson; the script states max|dv'_c| = 6.8e-5 / 9.8e-5 m/s between them).
namespace {
struct T6Row {
  double w0, beta, omega, vt;  // w0 [rad/s], beta, w' [rad/s], v'_t [m/s]
};
void check_test6(const Solid& solid, const std::vector<T6Row>& rows) {
  const double r = 0.1, vn = 0.2, mu = 0.4, e = 0.5;
  // dt = t_c/16000. Stick-slip switching in the attractive tail of LIGGGHTS' force makes beta
  // jitter with dt and onset phase by ~1e-4 at this N (measured: N = 2000 ... 64000, three
  // phases), about the uncertainty of the Richardson reference: tolerance 3e-4 on beta. The same
  // tangential-impulse error is (2/7) beta R w0 on v'_t and (5/7) beta w0 on w'.
  const double dt = hertz(solid, r, vn, false).t_c / 16000;
  const double tol_beta = 3e-4;
  for (const T6Row& row : rows) {
    SCOPED_TRACE(testing::Message() << solid.name << " w0=" << row.w0);
    ImpactSetup s = setup(ContactModel::LiggghtsHertz, material(solid, true, mu, e), solid, r, ImpactTarget::Wall, vn, dt);
    s.spin = row.w0;
    const ImpactResult res = simulate_impact(s);
    EXPECT_NEAR(res.normal_restitution, e, 2e-5);  // Verlet bias ~0.25/N (§1d)
    EXPECT_NEAR(-res.contact_point_velocity_after / (r * row.w0), row.beta, tol_beta + 5e-6);
    EXPECT_NEAR(res.angular_velocity_after, row.omega, 5.0 / 7.0 * tol_beta * row.w0 + 5e-5);
    EXPECT_NEAR(res.tangential_velocity_after, row.vt, 2.0 / 7.0 * tol_beta * r * row.w0 + 5e-6);
    // Identity of the harness: v'_c = v'_t + R w'.
    EXPECT_NEAR(res.contact_point_velocity_after, res.tangential_velocity_after + r * res.angular_velocity_after,
                1e-12);
  }
}
}  // namespace

TEST(ChungOoi, Test6SpinningSphereOnRigidPlane) {
  check_test6(kAlAlloy, {{0.175, -0.03134, 0.0539, -0.00484}, {0.3, -0.03060, 0.0923, -0.00831},
                         {0.42, -0.02975, 0.1289, -0.01164},  {0.6, -0.02815, 0.1835, -0.01666},
                         {0.8, -0.02580, 0.2433, -0.02227},   {1.0, -0.02279, 0.3020, -0.02792},
                         {1.2, -0.01912, 0.3592, -0.03363},   {1.5, -0.01257, 0.4420, -0.04232},
                         {2.0, 0.02079, 0.5417, -0.05833},    {2.4, 0.03558, 0.6247, -0.07101},
                         {2.8, 0.04268, 0.7146, -0.08341},    {3.0, 0.04398, 0.7629, -0.08948},
                         {3.5, 0.04209, 0.8948, -0.10421},    {4.0, 0.03699, 1.0372, -0.11851},
                         {6.0, -0.17767, 2.4757, -0.14097},   {8.0, -0.38441, 4.4823, -0.14071},
                         {10.0, -0.50781, 6.4844, -0.14062},  {12.0, -0.58994, 8.4852, -0.14059},
                         {14.0, -0.64853, 10.4853, -0.14059}, {21.0, -0.76578, 17.4867, -0.14053}});
  check_test6(kNylon, {{0.175, -0.02296, 0.0529, -0.00489}, {0.3, -0.02165, 0.0904, -0.00839},
                       {0.42, -0.02023, 0.1261, -0.01176},  {0.6, -0.01774, 0.1790, -0.01684},
                       {0.8, -0.01444, 0.2368, -0.02253},   {1.0, -0.01059, 0.2933, -0.02827},
                       {1.2, -0.00625, 0.3482, -0.03407},   {1.5, 0.00091, 0.4276, -0.04290},
                       {2.0, 0.03023, 0.5282, -0.05887},    {2.4, 0.04411, 0.6101, -0.07160},
                       {2.8, 0.05003, 0.6999, -0.08400},    {3.0, 0.05072, 0.7484, -0.09006},
                       {3.5, 0.04726, 0.8819, -0.10473},    {4.0, 0.04462, 1.0154, -0.11939},
                       {6.0, -0.17466, 2.4628, -0.14149},   {8.0, -0.38234, 4.4705, -0.14118},
                       {10.0, -0.50618, 6.4727, -0.14109},  {12.0, -0.58863, 8.4739, -0.14104},
                       {14.0, -0.64747, 10.4747, -0.14101}, {21.0, -0.76501, 17.4751, -0.14100}});
}

TEST(ChungOoi, Test6SlidingLimitIsExactForBrilliantov) {
  // §2 Test 6 sliding limit beta = x - 1 (x = 3.5 mu (1+e) v_n/(R w0)) and, equivalently,
  // v'_t = -mu (1+e) v_n, w' = w0 - 2.5 mu (1+e) v_n / R. Exact (round-off) for the brilliantov
  // law in gross sliding (x < 1 leaves the contact point sliding throughout), with e the measured
  // e_n: its tangential force is mu F_n at every step and F_n >= 0. (For liggghts-hertz the
  // attractive tail adds friction impulse: beta = -0.7658 instead of -0.8 at w0 = 21, above.)
  // A_n calibrated for e = 0.5 on a pair of these spheres at 0.2 m/s (the wall's e_n is higher).
  const double r = 0.1, vn = 0.2, mu = 0.4;
  for (const Solid& solid : {kAlAlloy, kNylon}) {
    const Material m = material(solid, true, mu, 0.5, vn);
    const double a_n = brilliantov_dissipation(m, 2 * r, solid.density);
    for (const double w0 : {6.0, 10.0, 14.0, 21.0}) {
      SCOPED_TRACE(testing::Message() << solid.name << " w0=" << w0);
      ImpactSetup s = setup(ContactModel::Brilliantov, m, solid, r, ImpactTarget::Wall, vn,
                            hertz(solid, r, vn, false).t_c / 2000);
      s.a_n = a_n;
      s.spin = w0;
      const ImpactResult res = simulate_impact(s);
      const double e_n = res.normal_restitution, x = 3.5 * mu * (1 + e_n) * vn / (r * w0);
      EXPECT_GT(e_n, 0.5);
      EXPECT_LT(e_n, 0.7);
      EXPECT_NEAR(-res.contact_point_velocity_after / (r * w0), x - 1, 1e-9);
      EXPECT_NEAR(res.tangential_velocity_after, -mu * (1 + e_n) * vn, 1e-11);
      EXPECT_NEAR(res.angular_velocity_after, w0 - 2.5 * mu * (1 + e_n) * vn / r, 1e-9 * w0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Test 7: two identical spheres, +-0.2 m/s head-on, equal and opposite spins w0 = 0.175...21
// rad/s, R = 0.1 m, mu = 0.4, e = 0.5 (Al alloy, copper). The contact points then move together
// (relative tangential velocity v - v - r(w0 + (-w0)) x n = 0), so no tangential force ever acts:
// w' = w0 and v'_t = 0 exactly (§2). Catches sign errors in w x r of either body.
TEST(ChungOoi, Test7OppositeSpinsKeepTheirSpin) {
  const double r = 0.1, v_rel = 0.4, mu = 0.4, e = 0.5;
  for (const ContactModel model : {ContactModel::LiggghtsHertz, ContactModel::Brilliantov}) {
    for (const Solid& solid : {kAlAlloy, kCopper}) {
      // brilliantov: A_n calibrated on this pair for e = 0.5 at the impact speed 0.4 m/s.
      const Material m = material(solid, false, mu, e, v_rel);
      const double a_n = model == ContactModel::Brilliantov ? brilliantov_dissipation(m, 2 * r, solid.density) : 0.0;
      for (const double w0 : {0.175, 1.0, 4.0, 10.0, 21.0}) {
        SCOPED_TRACE(testing::Message() << name_of(model) << " " << solid.name << " w0=" << w0);
        ImpactSetup s = setup(model, m, solid, r, ImpactTarget::Sphere, v_rel, hertz(solid, r, v_rel, true).t_c / 2000);
        s.a_n = a_n;
        s.spin = w0;
        const ImpactResult res = simulate_impact(s);
        EXPECT_DOUBLE_EQ(res.angular_velocity_after, w0);
        EXPECT_EQ(res.tangential_velocity_after, 0.0);
        EXPECT_EQ(res.contact_point_velocity_after, 0.0);
        // Normal restitution unaffected by the spin; both laws give e = 0.5 here (liggghts: by
        // construction; brilliantov: calibrated at this speed), up to the first-order Verlet bias
        // at N ~ 2000: 0.36/N and 0.16/N worst case (§1d), i.e. <= 2e-4.
        EXPECT_NEAR(res.normal_restitution / e - 1, 0, 2e-4);
      }
    }
  }
}
