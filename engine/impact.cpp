#include "engine/impact.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"

namespace pipeflow {

namespace {

template <class Law>
ImpactResult run(const ImpactSetup& s, double a_n) {
  const double r = 0.5 * s.diameter;
  const double m = sphere_mass(r, s.density);
  const double inv_i = 1.0 / (0.4 * m * r * r);
  const bool wall = s.target == ImpactTarget::Wall;
  const ContactPair pair = wall ? ContactPair{r, m} : ContactPair{0.5 * r, 0.5 * m};
  const typename Law::Params prm = Law::params(s.material, pair, a_n);

  // Frame: contact normal n = +x from the target to the sphere, incident tangential direction
  // t = +y, spin axis t x n = -z.
  const Vec3 n(1, 0, 0), t(0, 1, 0), axis = t.cross(n);
  const double th = s.angle_deg * kPi / 180.0;
  const Vec3 vrel = s.speed * (-std::cos(th) * n + std::sin(th) * t);
  // Body 0: the sphere; body 1: the target sphere (absent for the wall, which stays at x = 0).
  Vec3 x0, x1 = Vec3::Zero(), v0, v1 = Vec3::Zero(), w0 = s.spin * axis, w1 = Vec3::Zero();
  const double contact_dist = wall ? r : 2 * r;
  const double gap = s.phase * s.dt * s.speed * std::cos(th);
  x0 = (contact_dist + gap) * n;
  if (wall) {
    v0 = vrel;
  } else {
    v0 = 0.5 * vrel;
    v1 = -0.5 * vrel;
    w1 = -w0;
  }
  Vec3 f0 = Vec3::Zero(), t0 = Vec3::Zero(), t1 = Vec3::Zero();
  Vec3 spring = Vec3::Zero();
  bool touched = false;
  ImpactResult out{};
  out.a_n = a_n;
  const double h = 0.5 * s.dt;
  const long max_steps = static_cast<long>(1e8);
  for (long step = 0; step < max_steps; ++step) {
    // Kick, drift (engine order: velocity Verlet, forces at x_{n+1} with v_{n+1/2}).
    v0 += (h / m) * f0;
    w0 += (h * inv_i) * t0;
    if (!wall) {
      v1 -= (h / m) * f0;
      w1 += (h * inv_i) * t1;
    }
    x0 += s.dt * v0;
    x1 += s.dt * v1;
    // Contact.
    Vec3 d = wall ? Vec3(x0.x(), 0, 0) : Vec3(x0 - x1);
    const double dist = d.norm();
    f0.setZero();
    t0.setZero();
    t1.setZero();
    if (dist < contact_dist) {
      touched = true;
      ++out.steps_in_contact;
      const Vec3 nrm = d / dist;
      Vec3 vc = v0 - v1 - (r * w0 + (wall ? 0.0 : r) * w1).cross(nrm);
      const double vn = vc.dot(nrm);
      const ContactKinematics ck{contact_dist - dist, -vn, nrm, vc - vn * nrm};
      const bool friction = s.material.friction > 0;
      const ContactForce cf = friction ? Law::template evaluate<true>(prm, ck, spring, s.dt)
                                       : Law::template evaluate<false>(prm, ck, spring, s.dt);
      f0 = cf.fn * nrm + cf.ft;
      const Vec3 nxf = nrm.cross(cf.ft);
      t0 = -r * nxf;
      t1 = -r * nxf;
      out.max_overlap = std::max(out.max_overlap, ck.xi);
      out.max_normal_force = std::max(out.max_normal_force, cf.fn);
    } else if (touched) {
      spring.setZero();
      // Separated: the final half kick carries no force, so the velocities are final.
      const Vec3 vr = v0 - v1;
      out.normal_restitution = vr.dot(n) / (s.speed * std::cos(th));
      const double vt_in = 0.5 * (wall ? 2.0 : 1.0) * s.speed * std::sin(th);
      out.tangential_velocity_after = v0.dot(t);
      out.tangential_restitution =
          vt_in != 0 ? v0.dot(t) / vt_in : std::numeric_limits<double>::quiet_NaN();
      const Vec3 vc = vr - (r * w0 + (wall ? 0.0 : r) * w1).cross(n);
      out.contact_point_velocity_after = vc.dot(t);
      out.rebound_angle_deg = std::atan2(vc.dot(t), vr.dot(n)) * 180.0 / kPi;
      out.angular_velocity_after = w0.dot(axis);
      out.contact_duration = static_cast<double>(out.steps_in_contact) * s.dt;
      return out;
    }
    v0 += (h / m) * f0;
    w0 += (h * inv_i) * t0;
    if (!wall) {
      v1 -= (h / m) * f0;
      w1 += (h * inv_i) * t1;
    }
  }
  throw std::runtime_error("simulate_impact: the spheres did not separate");
}

}  // namespace

ImpactResult simulate_impact(const ImpactSetup& s) {
  if (s.model == ContactModel::Brilliantov) {
    const double a_n = s.a_n >= 0 ? s.a_n : brilliantov_dissipation(s.material, s.diameter, s.density);
    return run<BrilliantovLaw>(s, a_n);
  }
  return run<LiggghtsHertzLaw>(s, 0.0);
}

}  // namespace pipeflow
