// The paper's contact law (contact model "brilliantov"): viscoelastic Hertz normal force and a
// Cundall-Strack tangential force with an incremental Mindlin spring. One pair in, force out.
#pragma once
#include <cmath>

#include "engine/contact/kinematics.hpp"
#include "engine/material.hpp"

namespace pipeflow {

struct BrilliantovLaw {
  static constexpr const char* name = "brilliantov";

  struct Params {
    double k;        ///< 2Y/(3(1-nu^2)) sqrt(R_eff)           [N/m^1.5]   (Eq. 3)
    double c_n;      ///< (3/2) A_n k                           [N s/m^1.5] (Eq. 1)
    double kt_coef;  ///< 4G/(2-nu) sqrt(R_eff): k_t = kt_coef sqrt(xi) [N/m^1.5] (Eq. 4)
    double ct_coef;  ///< A_t sqrt(R_eff), A_t = A_n Y/(1-nu^2): dashpot = ct_coef sqrt(xi) [N s/m^2]
    double mu;       ///< Coulomb friction coefficient
  };

  /// a_n: the dissipation constant A_n [s] (material.hpp calibrates it).
  static Params params(const Material& m, const ContactPair& p, double a_n) {
    const double nu = m.poisson_ratio, sr = std::sqrt(p.r_eff);
    const double k = hertz_k(m, p.r_eff);
    const double a_t = a_n * m.young_modulus / (1.0 - nu * nu);
    return {k, 1.5 * a_n * k, 4.0 * m.shear_modulus() / (2.0 - nu) * sr, a_t * sr, m.friction};
  }

  /// `spring` is the elastic tangential force F_el [N] carried from step to step.
  /// Always inlined into the force loop (measured: -3.6 % run time on the helix at dt auto,
  /// where GCC otherwise called it out of line from some of the three contact kinds).
  template <bool Friction>
  [[gnu::always_inline]] static ContactForce evaluate(const Params& p, const ContactKinematics& c,
                                                      Vec3& spring, double dt) {
    const double sq = std::sqrt(c.xi);
    // Eq. 1: F_n = max(0, k xi^{3/2} + (3/2) A_n k sqrt(xi) dxi/dt), repulsive only.
    double fn = sq * (p.k * c.xi + p.c_n * c.xidot);
    if (fn < 0.0) fn = 0.0;
    ContactForce out{fn, Vec3::Zero()};
    if constexpr (Friction) {
      // Eq. 4: incremental spring dF_el = -k_t v_t dt along the contact path, plus the dashpot
      // -A_t sqrt(R_eff xi) v_t; |F_t| capped at mu F_n, the spring then reset to the cap.
      rotate_into_tangent_plane(spring, c.n);
      spring -= (p.kt_coef * sq * dt) * c.vt;
      Vec3 ft = spring - (p.ct_coef * sq) * c.vt;
      const double cap = p.mu * fn;
      const double f2 = ft.squaredNorm();
      if (f2 > cap * cap) {
        ft *= cap / std::sqrt(f2);
        spring = ft;
      }
      out.ft = ft;
    }
    return out;
  }
};

}  // namespace pipeflow
