// Whole-pipe validation: momentum balance, free fall, energy conservation, containment,
// determinism, and the fast engine against the slow reference path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "engine/contact/kinematics.hpp"
#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/material.hpp"
#include "engine/observers.hpp"
#include "engine/reference_step.hpp"
#include "engine/texture.hpp"

#include "test_support.hpp"

using namespace pipeflow;

namespace {
Scene parse(const std::string& text) { return scene_from_json(Json::parse(text)); }
auto fresh(const Scene& s, EngineChoice c = EngineChoice::Specialized) { return test_support::fresh_engine(s, c); }
double total_mass(const Particles& p) {
  double m = 0;
  for (double x : p.mass) m += x;
  return m;
}
}  // namespace

TEST(PipeValidation, MomentumBalanceAtEverySample) {
  // dP_z/dt = -M g + F_wall,z. Over one sample interval the integrator applies exactly
  // -M g dt per step plus the wall impulse it reports, so the balance holds to round-off
  // (pair forces cancel pairwise): tolerance 1e-9 of M g dt_sample.
  const Scene s = parse(R"({"volume_fraction":0.3,"initial":{"radial_speed":0.3},
      "pipe":{"length":0.1,"texture":{"kind":"helix","pitch":0.02}},
      "time":{"duration":0.03,"sample_interval":0.001}})");
  auto e = fresh(s);
  Recorder rec(s);
  rec.record(*e);
  const double M = total_mass(e->particles());
  double wall_impulse_total = 0;
  for (int k = 0; k < 30; ++k) {
    e->advance(s.sample_every_steps());
    rec.record(*e);
    const Sample &a = rec.samples[rec.samples.size() - 2], &b = rec.samples.back();
    const double dt_s = b.time - a.time;
    const double expected = -M * kGravity * dt_s + b.wall_impulse_z;
    EXPECT_NEAR(b.momentum_z - a.momentum_z, expected, 1e-9 * M * kGravity * dt_s) << "sample " << k;
    wall_impulse_total += b.wall_impulse_z;
  }
  // The wall did carry load in this window (the check is not vacuous).
  EXPECT_GT(wall_impulse_total, 0.01 * M * kGravity * 0.03);
}

TEST(PipeValidation, FreeFallGivesMgtOverL) {
  // Contact-free pipe (no radial motion, grains never touch the wall): q(t) = M g t / L exactly
  // (velocity Verlet is exact for a constant force; the tolerance is round-off).
  const Scene s = parse(R"({"volume_fraction":0.05,"initial":{"radial_speed":0.0},"pipe":{"length":0.2},
      "time":{"duration":0.05,"sample_interval":0.005}})");
  auto e = fresh(s);
  Recorder rec(s);
  const double M = total_mass(e->particles()), L = s.pipe.length;
  for (int k = 0; k < 10; ++k) {
    e->advance(s.sample_every_steps());
    rec.record(*e);
    const Sample& x = rec.samples.back();
    EXPECT_EQ(x.wall_contacts, 0);
    // Round-off of up to 2e5 half-kick additions, ~2e5 x 1.1e-16 = 2e-11 relative.
    EXPECT_NEAR(x.mass_flux, M * kGravity * x.time / L, 1e-10 * M * kGravity * x.time / L);
  }
}

TEST(PipeValidation, ElasticFrictionlessEnergyIsConserved) {
  // e = 1 (A_n = 0), mu = 0: the energy of the motion relative to the free-falling centre of mass
  // (kinetic minus P_z^2/2M, plus the Hertz energy 2/5 k xi^{5/2} of every contact) is conserved.
  // Velocity Verlet's energy error per collision is ~1e-6 at dt = 5e-7 s (contact reference notes
  // §3.1); after ~thousands of collisions the drift must stay below 1e-4 of the energy.
  const Scene s = parse(R"({"volume_fraction":0.25,"material":{"restitution":1.0,"friction":0.0},
      "initial":{"radial_speed":0.3},"pipe":{"length":0.05}})");
  auto e = fresh(s);
  const double L = s.pipe.length, R = s.pipe_radius();
  auto energy = [&](const Engine& eng) {
    const Particles& p = eng.particles();
    double ke = 0, pz = 0, m = 0, pot = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 v = eng.velocity(i);  // synchronised with the positions
      ke += 0.5 * p.mass[i] * v.squaredNorm();
      pz += p.mass[i] * v.z();
      m += p.mass[i];
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        Vec3 d = p.x[i] - p.x[j];
        d.z() -= L * std::round(d.z() / L);
        const double xi = p.radius[i] + p.radius[j] - d.norm();
        const double reff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        if (xi > 0) pot += 0.4 * hertz_k(s.material, reff) * std::pow(xi, 2.5);
      }
      const double xw = std::hypot(p.x[i].x(), p.x[i].y()) - (R - p.radius[i]);
      if (xw > 0) pot += 0.4 * hertz_k(s.material, p.radius[i]) * std::pow(xw, 2.5);
    }
    return ke - 0.5 * pz * pz / m + pot;
  };
  const double e0 = energy(*e);
  std::int64_t contacts = 0;
  for (int k = 0; k < 40; ++k) {
    e->advance(1000);
    contacts += e->last_counters().pair_contacts + e->last_counters().wall_contacts;
    EXPECT_NEAR(energy(*e), e0, 1e-4 * e0) << "after " << (k + 1) * 1000 << " steps";
  }
  EXPECT_GT(contacts, 0);
}

TEST(PipeValidation, GrainsStayInsideAndMassIsConserved) {
  // Fast radial motion against a dense helix: no grain centre may cross the wall or enter a
  // texture sphere (tunnelling), overlaps stay small, the grain count and mass never change.
  const Scene s = parse(R"({"volume_fraction":0.3,"initial":{"radial_speed":1.0},
      "pipe":{"length":0.1,"texture":{"kind":"helix","pitch":0.01}},"time":{"duration":0.05}})");
  auto e = fresh(s);
  const double M0 = total_mass(e->particles());
  const std::size_t n0 = e->particles().size();
  const double R = s.pipe_radius(), L = s.pipe.length;
  for (int k = 0; k < 50; ++k) {
    e->advance(2000);
    const Particles& p = e->particles();
    ASSERT_EQ(p.size(), n0);
    EXPECT_DOUBLE_EQ(total_mass(p), M0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_LT(std::hypot(p.x[i].x(), p.x[i].y()), R - 0.9 * p.radius[i]) << "grain left the pipe";
      ASSERT_GE(p.x[i].z(), 0.0);
      ASSERT_LT(p.x[i].z(), L);
      for (const auto& t : e->texture()) {
        Vec3 d = p.x[i] - t.x;
        d.z() -= L * std::round(d.z() / L);
        ASSERT_GT(d.norm(), 0.9 * (p.radius[i] + t.radius)) << "grain inside a texture sphere";
      }
    }
    EXPECT_LT(e->interval_max_overlap_ratio(), 0.05);
  }
}

TEST(PipeValidation, FastEngineAgreesWithReferencePath) {
  // The same physics summed in a different order: trajectories agree to round-off amplified by
  // the collisions in 4000 steps; 1e-9 m is ~1e-6 of a diameter (a wrong force or missed contact
  // produces errors of order xi ~ 1e-6 m or more).
  const Scene s = parse(R"({"volume_fraction":0.3,"initial":{"radial_speed":0.3},
      "pipe":{"length":0.04,"texture":{"kind":"helix","pitch":0.02}},
      "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0016,"volume_share":0.5}]})");
  auto tex = make_texture(s);
  auto init = make_initial_state(s, tex);
  ReferenceSimulation ref(s, init.particles, tex);
  auto fast = make_engine(s, init.particles, tex);
  std::int64_t contacts = 0;
  for (int k = 0; k < 4; ++k) {
    fast->advance(1000);
    contacts += fast->last_counters().pair_contacts + fast->last_counters().texture_contacts +
                fast->last_counters().wall_contacts;
  }
  ref.advance(4000);
  const Particles &a = fast->particles(), &b = ref.particles();
  double worst = 0, worst_w = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::uint32_t id = a.id[k];
    ASSERT_EQ(b.id[id], id);
    Vec3 d = a.x[k] - b.x[id];
    d.z() -= s.pipe.length * std::round(d.z() / s.pipe.length);
    worst = std::max(worst, d.norm());
    worst_w = std::max(worst_w, (fast->angular_velocity(k) - b.omega[id]).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_w, 1e-3);  // rad/s; spins of colliding grains are O(10-100) rad/s
  EXPECT_GT(contacts, static_cast<std::int64_t>(a.size()) / 4);
}

TEST(PipeValidation, SpecialisedPathsMatchTheGeneralOneBitForBit) {
  // Compiling out texture, friction and the species table must not change a single bit.
  for (const char* text : {
           R"({"volume_fraction":0.3,"pipe":{"length":0.05}})",
           R"({"volume_fraction":0.3,"material":{"friction":0},"pipe":{"length":0.05}})",
           R"({"volume_fraction":0.3,"pipe":{"length":0.05,"texture":{"kind":"rings","pitch":0.01}}})",
           R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"pipe":{"length":0.05}})"}) {
    const Scene s = parse(text);
    auto a = fresh(s), b = fresh(s, EngineChoice::General);
    a->advance(3000);
    b->advance(3000);
    ASSERT_TRUE(a->particles().x == b->particles().x)  // bit for bit (Vec3Array ==)
        << a->variant().describe() << " differs from " << b->variant().describe();
  }
}
