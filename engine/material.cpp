#include "engine/material.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/types.hpp"

namespace pipeflow {

double hertz_k(const Material& m, double r_eff) {
  return 2.0 * m.young_modulus / (3.0 * (1.0 - m.poisson_ratio * m.poisson_ratio)) *
         std::sqrt(r_eff);
}

double hertz_contact_time(double k, double m_eff, double v) {
  constexpr double kTwoI = 2.0 * 1.4716376;  // 2 int_0^1 du / sqrt(1 - u^{5/2})
  const double x_max = std::pow(1.25 * m_eff * v * v / k, 0.4);  // maximum overlap [m]
  return kTwoI * x_max / v;
}

double hertz_overlap_ratio_per_speed(const Scene& s) {
  // C of one contact type: (5 m_eff / (4 k))^{2/5} / (2 r_min), from x_max at v = 1 m/s.
  auto c_of = [&](double r_eff, double m_eff, double r_min) {
    return std::pow(1.25 * m_eff / hertz_k(s.material, r_eff), 0.4) / (2.0 * r_min);
  };
  const double rg = 0.5 * s.texture_diameter();
  const bool texture = s.pipe.texture.kind != TextureKind::None;
  double c = 0;
  for (const auto& a : s.species) {
    const double ra = 0.5 * a.diameter, ma = sphere_mass(ra, a.density);
    for (const auto& b : s.species) {
      const double rb = 0.5 * b.diameter, mb = sphere_mass(rb, b.density);
      c = std::max(c, c_of(ra * rb / (ra + rb), ma * mb / (ma + mb), std::min(ra, rb)));
    }
    c = std::max(c, c_of(ra, ma, ra));  // flat wall: R_eff = r, infinite mass
    if (texture) c = std::max(c, c_of(ra * rg / (ra + rg), ma, std::min(ra, rg)));
  }
  return c;
}

double brilliantov_restitution_of_b(double b) {
  if (b <= 0) return 1.0;
  // Dimensionless impact of the viscoelastic law (docs/physics.md "Contact model brilliantov";
  // contact reference notes §1b, docs/validation.md): xi = X0 x, t = T0 s. Start slightly inside the
  // contact with the exact leading-order series x = s, x' = 1 so that sqrt(x) is regular.
  auto force = [b](double x, double xd) {
    if (x <= 0) return 0.0;
    double f = x * std::sqrt(x) + 1.5 * b * std::sqrt(x) * xd;
    return f > 0 ? f : 0.0;
  };
  const double h = 2e-5;
  double x = 0.0, v = 1.0;
  for (int i = 0; i < 400000000; ++i) {
    // Classical RK4 on (x, v).
    double k1x = v, k1v = -force(x, v);
    double k2x = v + 0.5 * h * k1v, k2v = -force(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    double k3x = v + 0.5 * h * k2v, k3v = -force(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    double k4x = v + h * k3v, k4v = -force(x + h * k3x, v + h * k3v);
    double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    // Separation: after maximum compression (v < 0) the force reaches zero (delayed recovery:
    // the grains then fly apart force-free) or the overlap closes.
    if (vn < 0 && (xn <= 0 || xn * std::sqrt(std::max(xn, 0.0)) + 1.5 * b * std::sqrt(std::max(xn, 0.0)) * vn <= 0)) {
      // Locate the zero of g = x^{3/2} + 1.5 b sqrt(x) v (or of x) linearly within the step;
      // v is nearly constant there because the force is small, so the error is O(h^2).
      auto g = [b](double xx, double vv) {
        if (xx <= 0) return xx;
        return std::sqrt(xx) * (xx + 1.5 * b * vv);
      };
      double g0 = g(x, v), g1 = g(xn, vn);
      double w = g0 / (g0 - g1);
      return -(v + w * (vn - v));
    }
    x = xn;
    v = vn;
  }
  throw std::runtime_error("brilliantov_restitution_of_b: no separation");
}

double brilliantov_b_for_restitution(double e) {
  if (e >= 1.0) return 0.0;
  // The same e is asked for by every run of a campaign: keep the last answer per thread.
  thread_local double last_e = -1.0, last_b = 0.0;
  if (e == last_e) return last_b;
  // Root of g(b) = e(b) - e, with e(b) decreasing: bracket it, then the Illinois variant of
  // regula falsi (superlinear; about 10 impact integrations instead of about 40 for bisection).
  double lo = 0.0, glo = 1.0 - e, hi = 1.0, ghi = brilliantov_restitution_of_b(hi) - e;
  while (ghi > 0) {
    lo = hi;
    glo = ghi;
    hi *= 2.0;
    ghi = brilliantov_restitution_of_b(hi) - e;
  }
  int kept = 0;  // +1: lo was replaced last time, -1: hi was
  double b = 0.5 * (lo + hi);
  for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
    b = (lo * ghi - hi * glo) / (ghi - glo);
    const double g = brilliantov_restitution_of_b(b) - e;
    if (g == 0.0 || std::fabs(g) < 1e-14) break;
    if (g > 0) {
      lo = b;
      glo = g;
      if (kept == 1) ghi *= 0.5;
      kept = 1;
    } else {
      hi = b;
      ghi = g;
      if (kept == -1) glo *= 0.5;
      kept = -1;
    }
  }
  last_e = e;
  last_b = b;
  return b;
}

double brilliantov_dissipation(const Material& m, double diameter, double density) {
  const double r = 0.5 * diameter;
  const double mass = sphere_mass(r, density);
  const double r_eff = 0.5 * r, m_eff = 0.5 * mass;
  const double k = hertz_k(m, r_eff);
  const double b = brilliantov_b_for_restitution(m.restitution);
  // b = A_n (k/m_eff)^{2/5} v^{1/5}  =>  A_n = b / ((k/m_eff)^{2/5} v^{1/5})  [s]
  return b / (std::pow(k / m_eff, 0.4) * std::pow(m.restitution_speed, 0.2));
}

double scene_dissipation(const Scene& s) {
  const Species* ref = &s.species[0];
  for (const auto& x : s.species)
    if (x.diameter > ref->diameter) ref = &x;
  return brilliantov_dissipation(s.material, ref->diameter, ref->density);
}

}  // namespace pipeflow
