// Benchmark (not a test): restitution error against the time step, issue 5 item 2a.
// For each contact law and impact speed, the head-on sphere-sphere restitution e(dt) of the
// engine's impact harness (velocity Verlet as in the engine) is compared with its converged value
// (dt = t_c / 20000), worst case and mean over 32 contact-onset phases. Beside it, a variant of the
// same integrator that feeds the damping a predicted full-step velocity
// v_{n+1} ~ v_{n+1/2} + (dt/2) a_n instead of v_{n+1/2} (a second-order estimate of the overlap
// rate), to see whether a higher-order treatment of the dissipative force buys larger steps.
//   build/tests/bench/dt/restitution_dt        (prints a Markdown table)
#include <cmath>
#include <cstdio>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"
#include "engine/impact.hpp"
#include "engine/material.hpp"

using namespace pipeflow;

namespace {

/// Head-on impact in the relative coordinate (gap x, approach speed v), engine Verlet order:
/// half kick, drift, force, half kick. predictor: damping sees v_{n+1/2} + (dt/2) f_n / m_eff.
template <class Law>
double restitution_1d(const typename Law::Params& prm, double m_eff, double v, double dt,
                      double phase, bool predictor) {
  const double h = 0.5 * dt;
  double gap = phase * dt * v, u = -v, f = 0;
  bool touched = false;
  Vec3 spring = Vec3::Zero();
  for (long s = 0; s < 100000000L; ++s) {
    u += h * f / m_eff;
    gap += dt * u;
    const double f_prev = f;
    f = 0;
    if (gap < 0) {
      touched = true;
      const double un = predictor ? u + h * f_prev / m_eff : u;
      const ContactKinematics ck{-gap, -un, Vec3(1, 0, 0), Vec3::Zero()};
      f = Law::template evaluate<false>(prm, ck, spring, dt).fn;
    } else if (touched) {
      return u / v;
    }
    u += h * f / m_eff;
  }
  return NAN;
}

struct Stats { double max = 0, mean = 0; };

}  // namespace

int main() {
  Material mat;  // Table I
  const double d = 0.0024, rho = 2650, r = 0.5 * d, m = rho * 4.0 / 3.0 * kPi * r * r * r;
  const ContactPair pair{0.5 * r, 0.5 * m};
  const double a_n = brilliantov_dissipation(mat, d, rho);
  std::printf("| law | v [m/s] | dt [s] | N = t_c/dt | e converged | Verlet max / mean rel. error | predictor max / mean |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (ContactModel model : {ContactModel::Brilliantov, ContactModel::LiggghtsHertz}) {
    const bool bri = model == ContactModel::Brilliantov;
    const auto pb = BrilliantovLaw::params(mat, pair, a_n);
    const auto pl = LiggghtsHertzLaw::params(mat, pair, 0.0);
    for (double v : {0.15, 1.0}) {
      const double t_c = hertz_contact_time(hertz_k(mat, pair.r_eff), pair.m_eff, v);
      auto engine_e = [&](double dt, double phase) {
        ImpactSetup s;
        s.model = model;
        s.material = mat;
        s.material.friction = 0;  // head-on: no tangential force
        s.speed = v;
        s.dt = dt;
        s.phase = phase;
        return simulate_impact(s).normal_restitution;
      };
      auto predicted_e = [&](double dt, double phase) {
        return bri ? restitution_1d<BrilliantovLaw>(pb, pair.m_eff, v, dt, phase, true)
                   : restitution_1d<LiggghtsHertzLaw>(pl, pair.m_eff, v, dt, phase, true);
      };
      const double e_ref = engine_e(t_c / 20000, 0.5);
      for (double dt : {5e-7, 1e-6, 2e-6, 4e-6, 6e-6, 8e-6, 1e-5}) {
        Stats a, b;
        constexpr int kPhases = 32;
        for (int k = 0; k < kPhases; ++k) {
          const double ph = (k + 0.5) / kPhases;
          const double ea = (engine_e(dt, ph) - e_ref) / e_ref, eb = (predicted_e(dt, ph) - e_ref) / e_ref;
          a.max = std::max(a.max, std::fabs(ea));
          b.max = std::max(b.max, std::fabs(eb));
          a.mean += ea / kPhases;
          b.mean += eb / kPhases;
        }
        std::printf("| %s | %.2f | %.0e | %.1f | %.6f | %.2e / %+.2e | %.2e / %+.2e |\n",
                    bri ? "brilliantov" : "liggghts-hertz", v, dt, t_c / dt, e_ref, a.max, a.mean,
                    b.max, b.mean);
      }
    }
  }
  return 0;
}
