// Contact model "liggghts-hertz": the Hertz-Mindlin law of LIGGGHTS' `pair gran model hertz
// tangential history` (limitForce off, its default), written from its published equations
// (contact-physics.md §1c), so that runs can be set beside LIGGGHTS directly.
#pragma once
#include <cmath>

#include "engine/contact/kinematics.hpp"
#include "engine/material.hpp"

namespace pipeflow {

struct LiggghtsHertzLaw {
  static constexpr const char* name = "liggghts-hertz";

  struct Params {
    double kn_coef;  ///< 4/3 Y* sqrt(R*): F_el = kn_coef xi^{3/2}                      [N/m^1.5]
    double gn_coef;  ///< 2 sqrt(5/6) |beta| sqrt(2 Y* sqrt(R*) m*): gamma_n = gn_coef xi^{1/4}
    double kt_coef;  ///< 8 G* sqrt(R*): k_t = kt_coef sqrt(xi)                          [N/m^1.5]
    double gt_coef;  ///< 2 sqrt(5/6) |beta| sqrt(kt_coef m*): gamma_t = gt_coef xi^{1/4}
    double mu;
  };

  /// Same-material pair: Y* = Y/(2(1-nu^2)), G* = G/(2(2-nu)); beta = ln e / sqrt(ln^2 e + pi^2).
  static Params params(const Material& m, const ContactPair& p, double /*a_n*/) {
    const double nu = m.poisson_ratio, sr = std::sqrt(p.r_eff);
    const double y_star = m.young_modulus / (2.0 * (1.0 - nu * nu));
    const double g_star = m.shear_modulus() / (2.0 * (2.0 - nu));
    const double ln_e = std::log(m.restitution);
    const double beta = ln_e / std::sqrt(ln_e * ln_e + kPi * kPi);
    const double c = 2.0 * std::sqrt(5.0 / 6.0) * std::fabs(beta);
    const double kt = 8.0 * g_star * sr;
    return {4.0 / 3.0 * y_star * sr, c * std::sqrt(2.0 * y_star * sr * p.m_eff), kt,
            c * std::sqrt(kt * p.m_eff), m.friction};
  }

  /// `spring` is the accumulated tangential displacement s [m] (total, not incremental).
  /// Always inlined into the force loop (measured: -3.6 % run time on the helix at dt auto,
  /// where GCC otherwise called it out of line from some of the three contact kinds).
  template <bool Friction>
  [[gnu::always_inline]] static ContactForce evaluate(const Params& p, const ContactKinematics& c,
                                                      Vec3& spring, double dt) {
    const double sq = std::sqrt(c.xi), q = std::sqrt(sq);
    // F_n = k_n xi + gamma_n dxi/dt with k_n = 4/3 Y* sqrt(R* xi); attraction allowed.
    const double fn = p.kn_coef * sq * c.xi + p.gn_coef * q * c.xidot;
    ContactForce out{fn, Vec3::Zero()};
    if constexpr (Friction) {
      rotate_into_tangent_plane(spring, c.n);
      spring += dt * c.vt;
      const double kt = p.kt_coef * sq;
      const double cap = p.mu * std::fabs(fn);
      const double s2 = spring.squaredNorm();
      if (kt * kt * s2 > cap * cap) {
        // Gross sliding: F_t = -mu |F_n| s/|s| without damping, s rescaled to match.
        const double s = std::sqrt(s2);
        out.ft = -(cap / s) * spring;
        spring = -out.ft / kt;
      } else {
        out.ft = -kt * spring - (p.gt_coef * q) * c.vt;
      }
    }
    return out;
  }
};

}  // namespace pipeflow
