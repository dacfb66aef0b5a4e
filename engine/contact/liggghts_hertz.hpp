// Contact model "liggghts-hertz": the Hertz-Mindlin law of LIGGGHTS' `pair gran model hertz
// tangential history` (limitForce off, its default), written from its published equations
// (LIGGGHTS' documentation of pair gran; docs/physics.md "Contact model liggghts-hertz"), so that
// runs can be set beside LIGGGHTS directly.
#pragma once
#include <cmath>

#include "engine/contact/kinematics.hpp"
#include "engine/material.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // the lane types only cross always-inline calls

namespace pipeflow {

struct LiggghtsHertzLaw {
  static constexpr const char* name = "liggghts-hertz";

  /// The law's coefficients for one pair of species (T = double), or for W contacts' pairs side
  /// by side (T = simd::Vd<W>).
  template <class T>
  struct Coefs {
    T kn_coef;  ///< 4/3 Y* sqrt(R*): F_el = kn_coef xi^{3/2}                      [N/m^1.5]
    T gn_coef;  ///< 2 sqrt(5/6) |beta| sqrt(2 Y* sqrt(R*) m*): gamma_n = gn_coef xi^{1/4}
    T kt_coef;  ///< 8 G* sqrt(R*): k_t = kt_coef sqrt(xi)                          [N/m^1.5]
    T gt_coef;  ///< 2 sqrt(5/6) |beta| sqrt(kt_coef m*): gamma_t = gt_coef xi^{1/4}
    T mu;
  };
  using Params = Coefs<double>;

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

  /// `spring` is the accumulated tangential displacement s [m] (total, not incremental). T is
  /// double (one contact) or simd::Vd<W> (W contacts; the branch of the Coulomb cap is a lane
  /// select, both sides computed). Always inlined into the force loop.
  template <class T, bool Friction>
  [[gnu::always_inline]] static Force<T> force(const Coefs<T>& p, const Kinematics<T>& c, V3<T>& spring, T dt) {
    const T sq = lane_sqrt(c.xi), q = lane_sqrt(sq);
    // F_n = k_n xi + gamma_n dxi/dt with k_n = 4/3 Y* sqrt(R* xi); attraction allowed.
    const T fn = p.kn_coef * sq * c.xi + p.gn_coef * q * c.xidot;
    const T zero = constant<T>(0.0);
    Force<T> out{fn, {zero, zero, zero}};
    if constexpr (Friction) {
      // s rotated into the tangent plane, then s += v_t dt.
      const V3<T> s = rotate_into_tangent_plane(spring, c.n) + dt * c.vt;
      const T kt = p.kt_coef * sq;
      const T cap = p.mu * lane_abs(fn);
      const T s2 = dot(s, s);
      // Gross sliding when k_t |s| > mu |F_n|: F_t = -mu |F_n| s/|s| without damping, s rescaled
      // to match (s = -F_t / k_t); else F_t = -k_t s - gamma_t v_t.
      const auto sliding = kt * kt * s2 > cap * cap;
      const V3<T> ft_slide = (-(cap / lane_sqrt(s2))) * s;
      const V3<T> ft_stick = (-kt) * s - (p.gt_coef * q) * c.vt;
      out.ft = select(sliding, ft_slide, ft_stick);
      spring = select(sliding, (-ft_slide) / kt, s);
    }
    return out;
  }

  /// One contact on Eigen vectors (the reference paths).
  template <bool Friction>
  static ContactForce evaluate(const Params& p, const ContactKinematics& c, Vec3& spring, double dt) {
    return evaluate_one<LiggghtsHertzLaw, Friction>(p, c, spring, dt);
  }
};

}  // namespace pipeflow

#pragma GCC diagnostic pop
