// Simulation<Law, Features>: the one shared loop over contacts (grain pairs, cylinder wall,
// texture spheres) and the velocity-Verlet integrator. Features a scene does not use are
// compiled out: the template is chosen once per run by make_engine(), never branched per pair.
#pragma once
#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/contact/kinematics.hpp"
#include "engine/engine.hpp"
#include "engine/kernels/kick_drift.hpp"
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

  Simulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture, double a_n,
             SimdIsa isa = simd_isa())
      : Engine(scene, std::move(p), std::move(texture), a_n, isa),
        kick_drift_{kick_drift_kernel(isa, F::friction, RebuildCriterion::Absolute),
                    kick_drift_kernel(isa, F::friction, RebuildCriterion::BulkRelative),
                    kick_drift_kernel(isa, F::friction, RebuildCriterion::BulkRelativeTextured)} {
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
    // Grain pairs follow the motion relative to the bulk; a texture list, the absolute motion.
    nl_.criterion = texture_.empty() ? RebuildCriterion::BulkRelative : RebuildCriterion::BulkRelativeTextured;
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

  /// The step loop is compiled once per instruction set (GCC's target attribute; the step, the
  /// force loop and the contact laws are always inlined into it), so the scalar contact code
  /// also gets the wider set's encodings. -ffp-contract=off keeps every clone's bits equal.
  void advance(std::int64_t steps) override {
    switch (simd_) {
      case SimdIsa::Avx512: return advance_avx512(steps);
      case SimdIsa::Avx2: return advance_avx2(steps);
      case SimdIsa::Scalar:
      case SimdIsa::Sse2: break;
    }
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  EngineVariant variant() const override {
    return {scene_.contact_model, F::texture, F::friction, F::poly};
  }

 private:
  __attribute__((target("avx2"))) void advance_avx2(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }
  __attribute__((target("avx512f"))) void advance_avx512(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  NeighborList& neighbors() override { return nl_; }
  const NeighborList& neighbors() const override { return nl_; }

  /// Velocity Verlet (kick-drift-kick) with the closing half kick of one step fused with the
  /// opening half kick of the next: the stored v is v_{n-1/2}, so one full kick
  /// v_{n+1/2} = v_{n-1/2} + dt a_n, the drift x_{n+1} = x_n + dt v_{n+1/2}, then a_{n+1} from
  /// (x_{n+1}, v_{n+1/2}). Mathematically the same scheme as LIGGGHTS nve/sphere; synchronised
  /// velocities v_n = v_{n-1/2} + dt/2 a_n come from Engine::velocity().
  [[gnu::always_inline]] void step() {
    // The criterion is fixed for the run: one branch per step, none per grain.
    switch (nl_.criterion) {
      case RebuildCriterion::BulkRelative: return step_with<RebuildCriterion::BulkRelative>();
      case RebuildCriterion::BulkRelativeTextured: return step_with<RebuildCriterion::BulkRelativeTextured>();
      case RebuildCriterion::Absolute: return step_with<RebuildCriterion::Absolute>();
    }
  }

  template <RebuildCriterion C>
  [[gnu::always_inline]] void step_with() {
    const double L = scene_.pipe.length;
    const RebuildCheck check = simd_ == SimdIsa::Scalar
                                   ? kick_drift_scalar<C>()
                                   : kick_drift_[static_cast<int>(C)](kick_drift_arrays(), dt_, L);
    if (check.needed<C>(nl_.skin(), L)) nl_.build(p_);
    const double fw_old = counters_.wall_force_z;
    compute_forces();
    wall_impulse_z_ += 0.5 * dt_ * (fw_old + counters_.wall_force_z);
    ++step_;
  }

  /// The kick/drift pass one grain at a time on 3-vectors: the reference of the vectorised
  /// kernels (engine/kernels/kick_drift.hpp), and the pass of the General engine.
  template <RebuildCriterion C>
  RebuildCheck kick_drift_scalar() {
    const std::size_t n = p_.size();
    const double L = scene_.pipe.length, halfL = 0.5 * L, dt = dt_;
    RebuildCheck check;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 v = p_.v.get(i) + (dt * p_.inv_mass[i]) * p_.f.get(i);
      p_.v.set(i, v);
      if constexpr (F::friction) {
        p_.omega.set(i, p_.omega.get(i) + (dt * p_.inv_inertia[i]) * p_.tau.get(i));
        p_.tau.set(i, Vec3::Zero());
      }
      p_.f.set(i, gravity_force(p_.mass[i]));  // a_n is used: start a_{n+1} (see reset_force)
      Vec3 x = p_.x.get(i) + dt * v;
      if (x.z() >= L) x.z() -= L;
      else if (x.z() < 0) x.z() += L;
      p_.x.set(i, x);
      Vec3 d = x - nl_.x_at_build.get(i);
      if (d.z() > halfL) d.z() -= L;
      else if (d.z() < -halfL) d.z() += L;
      check.add<C>(d);
    }
    return check;
  }

  KickDriftArrays kick_drift_arrays() {
    return {p_.x.x(),     p_.x.y(),     p_.x.z(),     p_.v.x(),           p_.v.y(),
            p_.v.z(),     p_.f.x(),     p_.f.y(),     p_.f.z(),           p_.omega.x(),
            p_.omega.y(), p_.omega.z(), p_.tau.x(),   p_.tau.y(),         p_.tau.z(),
            nl_.x_at_build.x(), nl_.x_at_build.y(), nl_.x_at_build.z(), p_.inv_mass.data(),
            p_.inv_inertia.data(), p_.mass.data(), p_.size()};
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
  [[gnu::always_inline]] static Vec3 contact_velocity(const Vec3& vi, const Vec3& vj, const Vec3& wi, const Vec3& wj,
                               double ri, double rj, const Vec3& n) {
    Vec3 v = vi - vj;
    if constexpr (F::friction) v -= cross(ri * wi + rj * wj, n);
    return v;
  }

  /// Weight of a grain of mass m [kg]: f = (0, 0, -m g) [N].
  static Vec3 gravity_force(double m) { return Vec3(0, 0, -kGravity * m); }

  /// Force and torque of grain i before contacts: gravity only.
  void reset_force(std::size_t i) {
    p_.f[i] = gravity_force(p_.mass[i]);
    if constexpr (F::friction) p_.tau[i].setZero();
  }

  /// What the force loop accumulates for grain i and for the whole step.
  struct GrainSums {
    Vec3 f = Vec3::Zero(), tau = Vec3::Zero();  ///< contact force and torque on grain i
    bool touched = false;                        ///< some contact acted on i
  };
  struct StepSums {
    StepCounters c;
    double max_ratio;
    double max_approach;  ///< fastest overlap rate d(xi)/dt of any contact [m/s]
  };
  /// What a contact reads and writes of the grains, as component pointers taken once per force
  /// evaluation (locals of the loop after inlining, so never reloaded).
  struct GrainArrays {
    Vec3Ptr<const double> v, w;
    Vec3Ptr<double> f, tau;
  };

  /// Adds every contact force and torque to f and tau (which hold gravity, see reset_force).
  ///
  /// Shape: most listed entries are not in contact, so the scan over a grain's list is a tight
  /// loop on plain doubles (distance test, touch-flag clearing); a contact found is handed to
  /// pair_contact / wall_contact / texture_contact, which are always inlined (out of line they
  /// cost +12 % instructions on a contact-dense scene; docs/performance.md "Contact loop shape").
  ///
  /// Contact onsets: every list entry (and every grain for the cylinder) carries a touch flag,
  /// set while in contact. A contact found with its flag 0 is an onset (one increment of the
  /// species' counter); an entry found apart with its flag 1 has just separated: the flag and the
  /// tangential history are cleared together (a set history implies a set flag, so the apart
  /// path reads one byte instead of the 24-byte history).
  [[gnu::always_inline]] void compute_forces() {
    const std::size_t n = p_.size();
    const double L = scene_.pipe.length, halfL = 0.5 * L, R = scene_.pipe_radius();
    StepSums sums{StepCounters{}, max_overlap_ratio_, max_approach_speed_};
    // Raw array pointers: the arrays do not alias (a promise to the compiler).
    const double* __restrict px = p_.x.x();
    const double* __restrict py = p_.x.y();
    const double* __restrict pz = p_.x.z();
    const double* __restrict radius = p_.radius.data();
    const std::uint32_t* __restrict start = nl_.start.data();
    const std::uint32_t* __restrict partner = nl_.partner.data();
    Vec3* __restrict spring = nl_.spring.data();
    std::uint8_t* __restrict touch = nl_.touch.data();
    std::uint8_t* __restrict wall_touch = p_.wall_touch.data();
    ContactOnsets* __restrict onsets = onsets_.data();
    const GrainArrays a{std::as_const(p_.v).ptr(), std::as_const(p_.omega).ptr(), p_.f.ptr(), p_.tau.ptr()};
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = px[i], yi = py[i], zi = pz[i], ri = radius[i];
      GrainSums g;
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        const double dx = xi - px[j], dy = yi - py[j];
        double dz = zi - pz[j];
        if (dz > halfL) dz -= L;
        else if (dz < -halfL) dz += L;
        const double rsum = F::poly ? ri + radius[j] : 2 * ri;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rsum * rsum) {
          if (touch[k]) separate(touch[k], spring[k]);
          continue;
        }
        if (!touch[k]) pair_onset(touch[k], i, j, onsets);
        pair_contact(a, i, j, k, ri, Vec3(dx, dy, dz), r2, g, sums);
      }
      // Cylinder wall: contact when the distance from the axis rho > R - r.
      const double lim = R - ri;
      const double rho2 = xi * xi + yi * yi;
      if (rho2 > lim * lim) {
        if (!wall_touch[i]) fixed_onset(wall_touch[i], i, &ContactOnsets::wall, onsets);
        wall_contact(a, i, ri, xi, yi, rho2, lim, g, sums);
      } else if (wall_touch[i]) {
        separate(wall_touch[i], p_.wall_spring[i]);
      }
      if constexpr (F::texture) {
        const TextureSphere* __restrict tex = nl_.texture().data();
        const std::uint32_t* __restrict tpartner = nl_.tpartner.data();
        std::uint8_t* __restrict ttouch = nl_.ttouch.data();
        for (std::uint32_t k = nl_.tstart[i]; k < nl_.tstart[i + 1]; ++k) {
          const TextureSphere& t = tex[tpartner[k]];
          const double dx = xi - t.x.x(), dy = yi - t.x.y();
          double dz = zi - t.x.z();
          if (dz > halfL) dz -= L;
          else if (dz < -halfL) dz += L;
          const double rsum = ri + t.radius, r2 = dx * dx + dy * dy + dz * dz;
          if (r2 >= rsum * rsum) {
            if (ttouch[k]) separate(ttouch[k], nl_.tspring[k]);
            continue;
          }
          if (!ttouch[k]) fixed_onset(ttouch[k], i, &ContactOnsets::texture, onsets);
          texture_contact(a, i, k, ri, t.radius, Vec3(dx, dy, dz), r2, g, sums);
        }
      }
      if (g.touched) {
        a.f.add(i, g.f);
        if constexpr (F::friction) a.tau.add(i, g.tau);
      }
    }
    counters_ = sums.c;
    max_overlap_ratio_ = sums.max_ratio;
    max_approach_speed_ = sums.max_approach;
  }

  /// A contact that was on (flag set) is found apart: clear the flag and, with friction, the
  /// tangential history (the history of a contact that is over is forgotten, docs/physics.md).
  static void separate(std::uint8_t& flag, Vec3& history) {
    flag = 0;
    if constexpr (F::friction) history.setZero();
  }
  /// Species slot of grain i in the onset table (0 when there is one species).
  std::size_t onset_species(std::size_t i) const {
    if constexpr (F::poly) return p_.species[i];
    else return 0;
  }
  /// Pair (i, j) found in contact with its flag 0: one new contact for each of the two grains.
  void pair_onset(std::uint8_t& flag, std::size_t i, std::uint32_t j, ContactOnsets* __restrict onsets) const {
    flag = 1;
    ++onsets[onset_species(i)].grain;
    ++onsets[onset_species(j)].grain;
  }
  /// Grain i found touching a fixed body (cylinder or texture sphere) with its flag 0.
  void fixed_onset(std::uint8_t& flag, std::size_t i, std::int64_t ContactOnsets::*kind,
                   ContactOnsets* __restrict onsets) const {
    flag = 1;
    ++(onsets[onset_species(i)].*kind);
  }

  /// Grain pair (i, j) in contact (list entry k, radius r_i = ri): d = x_i - x_j (minimum image),
  /// r2 = |d|^2 < (r_i + r_j)^2.
  [[gnu::always_inline]] void pair_contact(const GrainArrays& a, std::size_t i, std::uint32_t j, std::uint32_t k, double ri,
                                           const Vec3& d, double r2, GrainSums& g, StepSums& s) {
    const double rj = F::poly ? p_.radius[j] : ri;
    const double dist = std::sqrt(r2);
    const Vec3 nrm = d / dist;
    const Vec3 wi = F::friction ? a.w.get(i) : Vec3::Zero();
    const Vec3 wj = F::friction ? a.w.get(j) : Vec3::Zero();
    const Vec3 vrel = contact_velocity(a.v.get(i), a.v.get(j), wi, wj, ri, rj, nrm);
    const double vn = vrel.dot(nrm);
    const ContactKinematics ck{ri + rj - dist, -vn, nrm, vrel - vn * nrm};
    const ContactForce cf =
        Law::template evaluate<F::friction>(pair_params(i, j), ck, nl_.spring[k], dt_);
    Vec3 force = cf.fn * nrm;
    if constexpr (F::friction) {
      force += cf.ft;
      // Torque on each body: (contact point - centre) x F_t = -r n x F_t (same sign for both).
      const Vec3 nxf = cross(nrm, cf.ft);
      g.tau -= ri * nxf;
      a.tau.sub(j, rj * nxf);
    }
    g.f += force;
    g.touched = true;
    a.f.sub(j, force);
    ++s.c.pair_contacts;
    s.max_ratio = std::max(s.max_ratio, ck.xi / (2 * std::min(ri, rj)));
    s.max_approach = std::max(s.max_approach, ck.xidot);
  }

  /// Grain i (radius ri, at x, y) touching the cylinder: rho2 = x^2 + y^2 > lim^2 with
  /// lim = R - ri; overlap xi = ri - (R - rho), normal pointing into the pipe.
  [[gnu::always_inline]] void wall_contact(const GrainArrays& a, std::size_t i, double ri, double x, double y, double rho2,
                                           double lim, GrainSums& g, StepSums& s) {
    const double rho = std::sqrt(rho2);
    const Vec3 nrm(-x / rho, -y / rho, 0.0);
    const double overlap = rho - lim;
    const Vec3 force = fixed_body_contact(a, i, ri, nrm, overlap, wall_params(i), p_.wall_spring[i], g, s);
    s.c.wall_force_z += force.z();
    ++s.c.wall_contacts;
    s.max_ratio = std::max(s.max_ratio, overlap / (2 * ri));
  }

  /// Grain i (radius ri) touching texture sphere (list entry k, radius rt): d = x_i - x_t,
  /// r2 = |d|^2.
  [[gnu::always_inline]] void texture_contact(const GrainArrays& a, std::size_t i, std::uint32_t k, double ri, double rt,
                                              const Vec3& d, double r2, GrainSums& g, StepSums& s) {
    const double dist = std::sqrt(r2), overlap = ri + rt - dist;
    const Vec3 force =
        fixed_body_contact(a, i, ri, d / dist, overlap, texture_params(i), nl_.tspring[k], g, s);
    s.c.wall_force_z += force.z();
    ++s.c.texture_contacts;
    s.max_ratio = std::max(s.max_ratio, overlap / (2 * std::min(ri, rt)));
  }

  /// Grain i (radius ri) against a body that does not move (cylinder or texture sphere): unit
  /// normal nrm from the body to i, overlap xi > 0 [m]. Adds force and torque to g; returns the
  /// force on i [N].
  [[gnu::always_inline]] Vec3 fixed_body_contact(const GrainArrays& a, std::size_t i, double ri, const Vec3& nrm,
                                                 double overlap, const Params& params, Vec3& spring,
                                                 GrainSums& g, StepSums& s) {
    const Vec3 wi = F::friction ? a.w.get(i) : Vec3::Zero();
    const Vec3 vrel = contact_velocity(a.v.get(i), Vec3::Zero(), wi, Vec3::Zero(), ri, 0.0, nrm);
    const double vn = vrel.dot(nrm);
    const ContactKinematics ck{overlap, -vn, nrm, vrel - vn * nrm};
    const ContactForce cf = Law::template evaluate<F::friction>(params, ck, spring, dt_);
    s.max_approach = std::max(s.max_approach, ck.xidot);
    Vec3 force = cf.fn * nrm;
    if constexpr (F::friction) {
      force += cf.ft;
      g.tau -= ri * cross(nrm, cf.ft);
    }
    g.f += force;
    g.touched = true;
    return force;
  }

  std::vector<Params> pair_, wall_, texture_params_;
  NeighborList nl_;
  KickDriftFn kick_drift_[3];  ///< by RebuildCriterion; not used when simd_ is Scalar
};

}  // namespace pipeflow
