// The two-body impact harness behind `pipeflow collide`, the contact-law tests and the
// restitution calibration checks: one sphere against an identical sphere or against a flat wall
// of the same material, integrated with the engine's own contact law and velocity Verlet.
#pragma once
#include "engine/scene.hpp"

namespace pipeflow {

enum class ImpactTarget { Sphere, Wall };

struct ImpactSetup {
  ContactModel model = ContactModel::Brilliantov;
  Material material;
  double diameter = 0.0024;  ///< [m]
  double density = 2650;     ///< [kg/m^3]
  double a_n = -1;           ///< Brilliantov A_n [s]; < 0: calibrate from material (pair of these spheres)
  double speed = 0.15;       ///< relative approach speed |v_rel| [m/s]
  double angle_deg = 0;      ///< incidence angle from the contact normal (0 = head-on)
  double spin = 0;           ///< initial spin W [rad/s] of the sphere, sign: contact-point velocity v_c = v_t + r W;
                             ///< a target sphere spins -W (equal and opposite, Chung & Ooi Test 7)
  ImpactTarget target = ImpactTarget::Sphere;
  double dt = 5e-7;          ///< [s]
  double phase = 0.5;        ///< contact starts this fraction of a step after a step boundary
};

struct ImpactResult {
  double normal_restitution;       ///< -v_n'/v_n of the relative centre velocity
  double tangential_restitution;   ///< v_t'/v_t of the sphere's centre (NaN when v_t = 0)
  double rebound_angle_deg;        ///< atan(v_c,t' / v_n') of the contact point (Chung & Ooi)
  double angular_velocity_after;   ///< W' [rad/s], same sign convention as ImpactSetup::spin
  double tangential_velocity_after;///< v_t' of the sphere's centre [m/s]
  double contact_point_velocity_after; ///< v_c,t' [m/s]
  double contact_duration;         ///< [s]
  double max_overlap;              ///< [m]
  double max_normal_force;         ///< [N]
  double a_n;                      ///< A_n used [s]
  long steps_in_contact;
};

ImpactResult simulate_impact(const ImpactSetup& setup);

}  // namespace pipeflow
