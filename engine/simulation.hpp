// Simulation<Law, Features>: the one shared loop over contacts (grain pairs, cylinder wall,
// texture spheres) and the velocity-Verlet integrator. Features a scene does not use are
// compiled out: the template is chosen once per run by make_engine(), never branched per pair.
#pragma once
#include <algorithm>
#include <cmath>

#include "engine/contact/kinematics.hpp"
#include "engine/engine.hpp"
#include "engine/material.hpp"
#include "engine/neighbors.hpp"

namespace pipeflow {

template <bool Texture, bool Friction, bool Polydisperse>
struct Features {
  static constexpr bool texture = Texture;    ///< wall texture spheres present
  static constexpr bool friction = Friction;  ///< mu > 0: tangential force, torque, rotation
  static constexpr bool poly = Polydisperse;  ///< more than one species: per-pair parameters
};

template <class Law, class F>
class Simulation final : public Engine {
 public:
  using Params = typename Law::Params;

  Simulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture, double a_n)
      : Engine(scene, std::move(p), std::move(texture), a_n) {
    const std::size_t ns = scene_.species.size();
    auto mass_of = [&](std::size_t s) {
      const double r = 0.5 * scene_.species[s].diameter;
      return sphere_mass(r, scene_.species[s].density);
    };
    const double rg = 0.5 * scene_.texture_diameter();
    for (std::size_t a = 0; a < ns; ++a) {
      const double ra = 0.5 * scene_.species[a].diameter, ma = mass_of(a);
      for (std::size_t b = 0; b < ns; ++b) {
        const double rb = 0.5 * scene_.species[b].diameter, mb = mass_of(b);
        pair_.push_back(Law::params(scene_.material, {ra * rb / (ra + rb), ma * mb / (ma + mb)}, a_n_));
      }
      // Flat-wall approximation for the cylinder: R_eff = r; the wall has infinite mass.
      wall_.push_back(Law::params(scene_.material, {ra, ma}, a_n_));
      texture_params_.push_back(Law::params(scene_.material, {ra * rg / (ra + rg), ma}, a_n_));
    }
    double rmax = 0;
    for (const auto& s : scene_.species) rmax = std::max(rmax, 0.5 * s.diameter);
    nl_.configure({scene_.pipe_radius(), scene_.pipe.length, rmax, neighbor_skin(scene_)}, texture_);
    // Without texture nothing is listed against a fixed body: follow motion relative to the bulk.
    nl_.criterion = texture_.empty() ? RebuildCriterion::BulkRelative : RebuildCriterion::Absolute;
    nl_.build(p_);
    for (std::size_t i = 0; i < p_.size(); ++i) reset_force(i);
    compute_forces();
    // Stored velocities are half-step velocities v_{n-1/2} (see step()); start from v_0 - dt/2 a_0.
    const double h = 0.5 * dt_;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] -= (h * p_.inv_mass[i]) * p_.f[i];
      if constexpr (F::friction) p_.omega[i] -= (h * p_.inv_inertia[i]) * p_.tau[i];
    }
  }

  void advance(std::int64_t steps) override {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  EngineVariant variant() const override {
    return {scene_.contact_model, F::texture, F::friction, F::poly};
  }

 private:
  NeighborList& neighbors() override { return nl_; }
  const NeighborList& neighbors() const override { return nl_; }

  /// Velocity Verlet (kick-drift-kick) with the closing half kick of one step fused with the
  /// opening half kick of the next: the stored v is v_{n-1/2}, so one full kick
  /// v_{n+1/2} = v_{n-1/2} + dt a_n, the drift x_{n+1} = x_n + dt v_{n+1/2}, then a_{n+1} from
  /// (x_{n+1}, v_{n+1/2}). Mathematically the same scheme as LIGGGHTS nve/sphere; synchronised
  /// velocities v_n = v_{n-1/2} + dt/2 a_n come from Engine::velocity().
  void step() {
    // The criterion is fixed for the run: one branch per step, none per grain.
    if (nl_.criterion == RebuildCriterion::BulkRelative) step_with<RebuildCriterion::BulkRelative>();
    else step_with<RebuildCriterion::Absolute>();
  }

  template <RebuildCriterion C>
  void step_with() {
    const std::size_t n = p_.size();
    const double L = scene_.pipe.length, halfL = 0.5 * L;
    // Raw array pointers: the arrays do not alias (a promise to the compiler; the measured
    // effect is small, docs/performance.md "Contact loop").
    Vec3* __restrict x = p_.x.data();
    Vec3* __restrict v = p_.v.data();
    const Vec3* __restrict x0 = nl_.x_at_build.data();
    const double* __restrict inv_mass = p_.inv_mass.data();
    RebuildCheck check;
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += (dt_ * inv_mass[i]) * p_.f[i];
      if constexpr (F::friction) p_.omega[i] += (dt_ * p_.inv_inertia[i]) * p_.tau[i];
      reset_force(i);  // a_n is used: start a_{n+1} (same pass over f, tau)
      x[i] += dt_ * v[i];
      if (x[i].z() >= L) x[i].z() -= L;
      else if (x[i].z() < 0) x[i].z() += L;
      Vec3 d = x[i] - x0[i];
      if (d.z() > halfL) d.z() -= L;
      else if (d.z() < -halfL) d.z() += L;
      check.add<C>(d);
    }
    if (check.needed<C>(nl_.skin(), L)) nl_.build(p_);
    const double fw_old = counters_.wall_force_z;
    compute_forces();
    wall_impulse_z_ += 0.5 * dt_ * (fw_old + counters_.wall_force_z);
    ++step_;
  }

  const Params& pair_params(std::size_t i, std::size_t j) const {
    if constexpr (F::poly) return pair_[p_.species[i] * scene_.species.size() + p_.species[j]];
    else return pair_[0];
  }
  const Params& wall_params(std::size_t i) const {
    if constexpr (F::poly) return wall_[p_.species[i]];
    else return wall_[0];
  }
  const Params& texture_params(std::size_t i) const {
    if constexpr (F::poly) return texture_params_[p_.species[i]];
    else return texture_params_[0];
  }

  /// Relative velocity of the contact points of i and j (n from j to i, radii r_i, r_j).
  static Vec3 contact_velocity(const Vec3& vi, const Vec3& vj, const Vec3& wi, const Vec3& wj,
                               double ri, double rj, const Vec3& n) {
    Vec3 v = vi - vj;
    if constexpr (F::friction) v -= (ri * wi + rj * wj).cross(n);
    return v;
  }

  /// Force and torque of grain i before contacts: gravity only, f = (0, 0, -m g).
  void reset_force(std::size_t i) {
    p_.f[i] = Vec3(0, 0, -kGravity * p_.mass[i]);
    if constexpr (F::friction) p_.tau[i].setZero();
  }

  /// Adds every contact force and torque to f and tau (which hold gravity, see reset_force).
  void compute_forces() {
    const std::size_t n = p_.size();
    const double L = scene_.pipe.length, halfL = 0.5 * L, R = scene_.pipe_radius();
    StepCounters c;
    double max_ratio = max_overlap_ratio_;
    // Raw array pointers (see step()).
    const Vec3* __restrict x = p_.x.data();
    const Vec3* __restrict v = p_.v.data();
    const double* __restrict radius = p_.radius.data();
    const std::uint32_t* __restrict start = nl_.start.data();
    const std::uint32_t* __restrict partner = nl_.partner.data();
    Vec3* __restrict f = p_.f.data();
    Vec3* __restrict spring = nl_.spring.data();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 xi = x[i], vi = v[i];
      const Vec3 wi = F::friction ? p_.omega[i] : Vec3::Zero();
      const double ri = radius[i];
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        Vec3 d = xi - x[j];
        if (d.z() > halfL) d.z() -= L;
        else if (d.z() < -halfL) d.z() += L;
        const double rj = F::poly ? radius[j] : ri, rsum = ri + rj, r2 = d.squaredNorm();
        if (r2 >= rsum * rsum) {
          if constexpr (F::friction) clear_history(spring[k]);
          continue;
        }
        const double dist = std::sqrt(r2);
        const Vec3 nrm = d / dist;
        const Vec3 vrel = contact_velocity(vi, v[j], wi, F::friction ? p_.omega[j] : Vec3::Zero(),
                                           ri, rj, nrm);
        const double vn = vrel.dot(nrm);
        const ContactKinematics ck{rsum - dist, -vn, nrm, vrel - vn * nrm};
        const ContactForce cf =
            Law::template evaluate<F::friction>(pair_params(i, j), ck, spring[k], dt_);
        Vec3 force = cf.fn * nrm;
        if constexpr (F::friction) {
          force += cf.ft;
          // Torque on each body: (contact point - centre) x F_t = -r n x F_t (same sign for both).
          const Vec3 nxf = nrm.cross(cf.ft);
          ti -= ri * nxf;
          p_.tau[j] -= rj * nxf;
        }
        fi += force;
        f[j] -= force;
        ++c.pair_contacts;
        max_ratio = std::max(max_ratio, ck.xi / (2 * std::min(ri, rj)));
      }
      // Cylinder wall: overlap xi = r - (R - rho), normal pointing into the pipe.
      const double rho2 = xi.x() * xi.x() + xi.y() * xi.y();
      const double lim = R - ri;
      if (rho2 > lim * lim) {
        const double rho = std::sqrt(rho2);
        const Vec3 nrm(-xi.x() / rho, -xi.y() / rho, 0.0);
        const Vec3 vrel = contact_velocity(vi, Vec3::Zero(), wi, Vec3::Zero(), ri, 0.0, nrm);
        const double vn = vrel.dot(nrm);
        const ContactKinematics ck{rho - lim, -vn, nrm, vrel - vn * nrm};
        const ContactForce cf =
            Law::template evaluate<F::friction>(wall_params(i), ck, p_.wall_spring[i], dt_);
        Vec3 force = cf.fn * nrm;
        if constexpr (F::friction) {
          force += cf.ft;
          ti -= ri * nrm.cross(cf.ft);
        }
        fi += force;
        c.wall_force_z += force.z();
        ++c.wall_contacts;
        max_ratio = std::max(max_ratio, ck.xi / (2 * ri));
      } else if constexpr (F::friction) {
        p_.wall_spring[i].setZero();
      }
      if constexpr (F::texture) {
        const auto& tex = nl_.texture();
        for (std::uint32_t k = nl_.tstart[i]; k < nl_.tstart[i + 1]; ++k) {
          const TextureSphere& t = tex[nl_.tpartner[k]];
          Vec3 d = xi - t.x;
          if (d.z() > halfL) d.z() -= L;
          else if (d.z() < -halfL) d.z() += L;
          const double rsum = ri + t.radius, r2 = d.squaredNorm();
          if (r2 >= rsum * rsum) {
            if constexpr (F::friction) clear_history(nl_.tspring[k]);
            continue;
          }
          const double dist = std::sqrt(r2);
          const Vec3 nrm = d / dist;
          const Vec3 vrel = contact_velocity(vi, Vec3::Zero(), wi, Vec3::Zero(), ri, t.radius, nrm);
          const double vn = vrel.dot(nrm);
          const ContactKinematics ck{rsum - dist, -vn, nrm, vrel - vn * nrm};
          const ContactForce cf =
              Law::template evaluate<F::friction>(texture_params(i), ck, nl_.tspring[k], dt_);
          Vec3 force = cf.fn * nrm;
          if constexpr (F::friction) {
            force += cf.ft;
            ti -= ri * nrm.cross(cf.ft);
          }
          fi += force;
          c.wall_force_z += force.z();
          ++c.texture_contacts;
          max_ratio = std::max(max_ratio, ck.xi / (2 * std::min(ri, t.radius)));
        }
      }
      f[i] += fi;
      if constexpr (F::friction) p_.tau[i] += ti;
    }
    counters_ = c;
    max_overlap_ratio_ = max_ratio;
  }

  std::vector<Params> pair_, wall_, texture_params_;
  NeighborList nl_;
};

}  // namespace pipeflow
