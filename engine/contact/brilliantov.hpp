// The paper's contact law (contact model "brilliantov"): viscoelastic Hertz normal force and a
// Cundall-Strack tangential force with an incremental Mindlin spring. One pair in, force out.
#pragma once
#include <cmath>

#include "engine/contact/kinematics.hpp"
#include "engine/material.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // the lane types only cross always-inline calls

namespace pipeflow {

struct BrilliantovLaw {
  static constexpr const char* name = "brilliantov";

  /// The law's coefficients for one pair of species (T = double), or for W contacts' pairs side
  /// by side (T = simd::Vd<W>).
  template <class T>
  struct Coefs {
    T k;        ///< 2Y/(3(1-nu^2)) sqrt(R_eff)           [N/m^1.5]   (Eq. 3)
    T c_n;      ///< (3/2) A_n k                           [N s/m^1.5] (Eq. 1)
    T kt_coef;  ///< 4G/(2-nu) sqrt(R_eff): k_t = kt_coef sqrt(xi) [N/m^1.5] (Eq. 4)
    T ct_coef;  ///< A_t sqrt(R_eff), A_t = A_n Y/(1-nu^2): dashpot = ct_coef sqrt(xi) [N s/m^2]
    T mu;       ///< Coulomb friction coefficient
  };
  using Params = Coefs<double>;

  /// a_n: the dissipation constant A_n [s] (material.hpp calibrates it).
  static Params params(const Material& m, const ContactPair& p, double a_n) {
    const double nu = m.poisson_ratio, sr = std::sqrt(p.r_eff);
    const double k = hertz_k(m, p.r_eff);
    const double a_t = a_n * m.young_modulus / (1.0 - nu * nu);
    return {k, 1.5 * a_n * k, 4.0 * m.shear_modulus() / (2.0 - nu) * sr, a_t * sr, m.friction};
  }

  /// `spring` is the elastic tangential force F_el [N] carried from step to step. T is double
  /// (one contact) or simd::Vd<W> (W contacts; the branches are lane selects, both sides
  /// computed). Always inlined into the force loop.
  template <class T, bool Friction>
  [[gnu::always_inline]] static Force<T> force(const Coefs<T>& p, const Kinematics<T>& c, V3<T>& spring, T dt) {
    const T sq = lane_sqrt(c.xi);
    const T zero = constant<T>(0.0);
    // Eq. 1: F_n = max(0, k xi^{3/2} + (3/2) A_n k sqrt(xi) dxi/dt), repulsive only.
    const T f = sq * (p.k * c.xi + p.c_n * c.xidot);
    const T fn = simd::select(f < zero, zero, f);
    Force<T> out{fn, {zero, zero, zero}};
    if constexpr (Friction) {
      // Eq. 4: incremental spring dF_el = -k_t v_t dt along the contact path, plus the dashpot
      // -A_t sqrt(R_eff xi) v_t; |F_t| capped at mu F_n, the spring then reset to the cap.
      const V3<T> s = rotate_into_tangent_plane(spring, c.n) - (p.kt_coef * sq * dt) * c.vt;
      const V3<T> ft = s - (p.ct_coef * sq) * c.vt;
      const T cap = p.mu * fn;
      const T f2 = dot(ft, ft);
      const auto capped = f2 > cap * cap;
      const V3<T> ft_capped = (cap / lane_sqrt(f2)) * ft;
      out.ft = select(capped, ft_capped, ft);
      spring = select(capped, ft_capped, s);
    }
    return out;
  }

  /// One contact on Eigen vectors (the reference paths).
  template <bool Friction>
  static ContactForce evaluate(const Params& p, const ContactKinematics& c, Vec3& spring, double dt) {
    return evaluate_one<BrilliantovLaw, Friction>(p, c, spring, dt);
  }
};

}  // namespace pipeflow

#pragma GCC diagnostic pop
