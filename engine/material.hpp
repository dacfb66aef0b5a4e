// Derived material constants of the contact laws and the calibration of the Brilliantov
// dissipation A_n from a restitution coefficient (the paper leaves A_n open).
#pragma once
#include "engine/scene.hpp"

namespace pipeflow {

/// Geometry and inertia of one contact type: a grain pair, a grain and the cylinder wall
/// (R_eff = r, flat-wall approximation), or a grain and a texture sphere (infinite mass).
struct ContactPair {
  double r_eff;  ///< R1 R2 / (R1 + R2) [m]; r for the flat wall
  double m_eff;  ///< m1 m2 / (m1 + m2) [kg]; m for a body of infinite mass
};

/// Hertz stiffness k = 2Y / (3(1 - nu^2)) sqrt(R_eff)  [N/m^1.5] (paper Eq. 3).
double hertz_k(const Material& m, double r_eff);

/// Duration of an elastic Hertz impact m_eff x'' = -k x^{3/2} at approach speed v [s]:
/// t_c = 2 I (x_max / v), x_max = (5 m_eff v^2 / (4 k))^{2/5}, I = int_0^1 du / sqrt(1 - u^{5/2})
/// = 1.4716, i.e. t_c = 3.2178 (m_eff / k)^{2/5} v^{-1/5}.
double hertz_contact_time(double k, double m_eff, double v);

/// Largest elastic Hertz overlap per diameter at approach speed v over the scene's contact types
/// (grain pairs of every two species, grain-wall, grain-texture sphere when the wall has texture):
/// x_max / (2 r_min) = C v^{4/5} with x_max = (5 m_eff v^2 / (4 k))^{2/5} and r_min the smaller
/// radius of the contact (as the engine's overlap ratio is measured). Returns C [(m/s)^-4/5].
double hertz_overlap_ratio_per_speed(const Scene& s);

/// Restitution of the clamped Brilliantov law as a function of the dimensionless damping
/// b = A_n (k/m_eff)^{2/5} v^{1/5}: integrates x'' = -x^{3/2} - (3/2) b sqrt(x) x' (force clamped
/// at 0) from x = 0, x' = 1 with RK4 until the force vanishes after maximum compression.
double brilliantov_restitution_of_b(double b);

/// The b giving restitution e (bisection on brilliantov_restitution_of_b). e = 0.5: b* = 0.46536.
double brilliantov_b_for_restitution(double e);

/// A_n [s] such that two spheres of diameter d and density rho colliding head-on at `speed`
/// rebound with restitution e (the pair used: two grains of the reference species).
double brilliantov_dissipation(const Material& m, double diameter, double density);

/// Brilliantov A_n of a scene: from material.restitution at material.restitution_speed for a pair
/// of d_ref grains (the largest species; its density).
double scene_dissipation(const Scene& s);

}  // namespace pipeflow
