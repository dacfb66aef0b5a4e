// Simulation<Law, Features>: the one shared loop over contacts (grain pairs, cylinder wall,
// texture spheres) and the velocity-Verlet integrator. Features a scene does not use are
// compiled out: the template is chosen once per run by make_engine(), never branched per pair.
#pragma once
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <utility>

#include "engine/contact/batch.hpp"
#include "engine/contact/kinematics.hpp"
#include "engine/engine.hpp"
#include "engine/kernels/kick_drift.hpp"
#include "engine/material.hpp"
#include "engine/neighbors.hpp"
#include "engine/parallel.hpp"
#include "engine/simulation_factory.hpp"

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
    nl_.configure({scene_.pipe_radius(), scene_.pipe.length, rmax, first_neighbor_skin(scene_), skin_rule(scene_)},
                  texture_);
    // Grain pairs follow the motion relative to the bulk; a texture list, the absolute motion.
    nl_.criterion = texture_.empty() ? RebuildCriterion::BulkRelative : RebuildCriterion::BulkRelativeTextured;
    nl_.build(p_);
    for (std::size_t i = 0; i < p_.size(); ++i) reset_force(i);
    compute_forces<1>();
    // Stored velocities are half-step velocities v_{n-1/2} (see step()); start from v_0 - dt/2 a_0.
    const double h = 0.5 * dt_;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] -= (h * p_.inv_mass[i]) * p_.f[i];
      if constexpr (F::friction) p_.omega[i] -= (h * p_.inv_inertia[i]) * p_.tau[i];
    }
  }

  /// The step loop is compiled once per instruction set (GCC's target attribute; the step, the
  /// force loop and the contact laws are always inlined into it) and evaluates W contacts per
  /// instruction (engine/contact/batch.hpp): W = 1 for the scalar reference, 2 for the x86-64
  /// baseline SSE2, 4 for AVX2, 8 for AVX-512F. -ffp-contract=off keeps every clone's bits equal.
  /// Sanitizer builds define PIPEFLOW_ONE_STEP_LOOP (engine/CMakeLists.txt): one clone at W = 2
  /// whatever the instruction set (its width-1 tails included), since the clones differ only in
  /// width and encodings (the Release suite tests them against each other), and compiling four
  /// instrumented copies of 16 force loops was most of CI's sanitizer build.
  void advance(std::int64_t steps) override {
    if (threads_used() > 1) return advance_parallel(steps);
#ifndef PIPEFLOW_ONE_STEP_LOOP
    switch (simd_) {
      case SimdIsa::Avx512: return advance_avx512(steps);
      case SimdIsa::Avx2: return advance_avx2(steps);
      case SimdIsa::Sse2: return advance_sse2(steps);
      case SimdIsa::Scalar: break;
    }
    for (std::int64_t s = 0; s < steps; ++s) step<1>();
#else
    for (std::int64_t s = 0; s < steps; ++s) step<2>();
#endif
  }

  EngineVariant variant() const override {
    return {scene_.contact_model, F::texture, F::friction, F::poly};
  }

 private:
#ifndef PIPEFLOW_ONE_STEP_LOOP
  [[gnu::noinline]] void advance_sse2(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step<2>();
  }
  __attribute__((target("avx2"))) void advance_avx2(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step<4>();
  }
  __attribute__((target("avx512f"))) void advance_avx512(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step<8>();
  }
#endif

  NeighborList& neighbors() override { return nl_; }
  const NeighborList& neighbors() const override { return nl_; }

  /// Velocity Verlet (kick-drift-kick) with the closing half kick of one step fused with the
  /// opening half kick of the next: the stored v is v_{n-1/2}, so one full kick
  /// v_{n+1/2} = v_{n-1/2} + dt a_n, the drift x_{n+1} = x_n + dt v_{n+1/2}, then a_{n+1} from
  /// (x_{n+1}, v_{n+1/2}). Mathematically the same scheme as LIGGGHTS nve/sphere; synchronised
  /// velocities v_n = v_{n-1/2} + dt/2 a_n come from Engine::velocity().
  template <int W>
  [[gnu::always_inline]] void step() {
    const double L = scene_.pipe.length;
    if (kick_drift_and_check(L)) nl_.rebuild(p_, 1, step_ + 1);  // the positions after step_'s drift
    const double fw_old = counters_.wall_force_z;
    compute_forces<W>();
    wall_impulse_z_ += 0.5 * dt_ * (fw_old + counters_.wall_force_z);
    ++step_;
  }

  /// The kick/drift pass and the rebuild criterion's test on its reduction. The criterion is
  /// fixed for the run: one branch per step, none per grain. (Not inlined into step: the force
  /// loop is then compiled once per instruction set, not once per criterion as well; that cut
  /// engine.cpp's compile 3x, and ASan's most of all.)
  [[gnu::noinline]] bool kick_drift_and_check(double L) {
    switch (nl_.criterion) {
      case RebuildCriterion::BulkRelative: return kick_drift_with<RebuildCriterion::BulkRelative>(L);
      case RebuildCriterion::BulkRelativeTextured: return kick_drift_with<RebuildCriterion::BulkRelativeTextured>(L);
      case RebuildCriterion::Absolute: break;
    }
    return kick_drift_with<RebuildCriterion::Absolute>(L);
  }

  template <RebuildCriterion C>
  bool kick_drift_with(double L) {
    return kick_drift_range<C>(0, p_.size(), L).template needed<C>(nl_.skin(), L);
  }

  /// The kick/drift pass over grains i0 <= i < i1 (the run's kernel, or the scalar reference
  /// when the run is scalar) and its rebuild reduction.
  template <RebuildCriterion C>
  RebuildCheck kick_drift_range(std::size_t i0, std::size_t i1, double L) {
    return simd_ == SimdIsa::Scalar ? kick_drift_scalar<C>(i0, i1)
                                    : kick_drift_[static_cast<int>(C)](kick_drift_arrays(i0, i1 - i0), dt_, L);
  }

  /// The kick/drift pass one grain at a time on 3-vectors: the reference of the vectorised
  /// kernels (engine/kernels/kick_drift.hpp), and the pass of the General engine.
  template <RebuildCriterion C>
  RebuildCheck kick_drift_scalar(std::size_t i0 = 0, std::size_t i1 = SIZE_MAX) {
    i1 = std::min(i1, p_.size());
    const double L = scene_.pipe.length, halfL = 0.5 * L, dt = dt_;
    RebuildCheck check;
    for (std::size_t i = i0; i < i1; ++i) {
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

  /// The pass's arrays from grain i0 on, n of them (all grains by default).
  KickDriftArrays kick_drift_arrays(std::size_t i0 = 0, std::size_t n = SIZE_MAX) {
    return {p_.x.x() + i0,     p_.x.y() + i0,     p_.x.z() + i0,     p_.v.x() + i0,     p_.v.y() + i0,
            p_.v.z() + i0,     p_.f.x() + i0,     p_.f.y() + i0,     p_.f.z() + i0,     p_.omega.x() + i0,
            p_.omega.y() + i0, p_.omega.z() + i0, p_.tau.x() + i0,   p_.tau.y() + i0,   p_.tau.z() + i0,
            nl_.x_at_build.x() + i0, nl_.x_at_build.y() + i0, nl_.x_at_build.z() + i0, p_.inv_mass.data() + i0,
            p_.inv_inertia.data() + i0, p_.mass.data() + i0, std::min(n, p_.size() - i0)};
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

  /// Weight of a grain of mass m [kg]: f = (0, 0, -m g) [N].
  static Vec3 gravity_force(double m) { return Vec3(0, 0, -kGravity * m); }

  /// Force and torque of grain i before contacts: gravity only.
  void reset_force(std::size_t i) {
    p_.f[i] = gravity_force(p_.mass[i]);
    if constexpr (F::friction) p_.tau[i].setZero();
  }

  /// What the force loop accumulates for grain i and for the whole step.
  struct GrainSums {
    Vec3 f = Vec3::Zero(), tau = Vec3::Zero();  ///< contact force and torque on grain i (some contact acted on it)
  };
  /// What a contact reads and writes of the grains, as component pointers taken once per force
  /// evaluation (locals of the loop after inlining, so never reloaded).
  struct GrainArrays {
    Vec3Ptr<const double> v, w;
    Vec3Ptr<double> f, tau;
  };
  struct StepSums {
    StepCounters c;
    double max_ratio;
    double max_approach;  ///< fastest overlap rate d(xi)/dt of any contact [m/s]
  };
  /// One thread: the reaction of a pair goes straight onto grain j, a fixed body's force along z
  /// into the running sum, grain i's own sums onto i once its contacts are done (own() is called
  /// for the grains some contact touched only).
  struct SerialSums : StepSums {
    [[gnu::always_inline]] static void react(const GrainArrays& a, std::uint32_t j, std::uint32_t /*k*/,
                                             const Vec3& force, const Vec3& torque_j) {
      a.f.sub(j, force);
      if constexpr (F::friction) a.tau.sub(j, torque_j);
    }
    void fixed_force_z(double fz) { this->c.wall_force_z += fz; }
    static void apart(std::uint32_t /*j*/, std::uint32_t /*k*/) {}
    [[gnu::always_inline]] static void own(const GrainArrays& a, std::size_t i, const GrainSums& g) {
      a.f.add(i, g.f);
      if constexpr (F::friction) a.tau.add(i, g.tau);
    }
  };
  /// A pair's reaction on its partner grain j: force and torque [N, N m] (one entry's 48 bytes
  /// together: the gather reads them by entry index).
  struct Reaction {
    Vec3 f, tau;
  };
  /// A chunk of grains on one of several threads. A grain whose pairs are all listed by grains
  /// of its own chunk (interior: most of them, the grains being sorted by cell, z-major) is
  /// written by that chunk only, as the serial loop writes it: reactions as the owners come, then
  /// its own sums. A boundary grain (some pair listed by a grain of another chunk) is written by
  /// no chunk: the reaction of each of its entries is kept in its slot for that entry (a grain's
  /// slots are contiguous, in list order) and its own sums per grain, and gather_range applies
  /// them afterwards in the serial loop's order. A fixed body's force along z goes into the
  /// chunk's sequence (reduce_chunks). So the bits do not depend on the chunks or the threads.
  ///
  /// The gather needs no test: a slot holds +0 while its entry is apart (zeroed at the list build
  /// and when the entry separates), and x - (+0) is x for every double x, -0 included. The own
  /// sums are kept negated, -g when some contact touched i, else +0 (set before the chunk's loop,
  /// which then writes the touched grains' only), and subtracted: f - (-g) is
  /// f + g exactly (IEEE negation is exact), and f - (+0) is f, where adding an untouched +0 would
  /// turn a -0 into +0.
  struct ChunkSums : StepSums {
    Reaction* reaction;               ///< per slot: the reaction on the partner grain
    const std::uint32_t* slot;        ///< per list entry: its slot
    const std::uint8_t* boundary;     ///< per grain: 1 for a boundary grain
    Vec3Ptr<double> ng, nt;           ///< per boundary grain: minus its own force and torque sums, or +0
    std::vector<double>* fixed_fz;    ///< the chunk's fixed-body forces along z, in loop order
    [[gnu::always_inline]] void react(const GrainArrays& a, std::uint32_t j, std::uint32_t k, const Vec3& force,
                                      const Vec3& torque_j) const {
      if (!boundary[j]) return SerialSums::react(a, j, k, force, torque_j);
      Reaction& r = reaction[slot[k]];
      r.f = force;
      if constexpr (F::friction) r.tau = torque_j;
    }
    void apart(std::uint32_t j, std::uint32_t k) const {
      if (boundary[j]) reaction[slot[k]] = Reaction{Vec3::Zero(), Vec3::Zero()};
    }
    void fixed_force_z(double fz) { fixed_fz->push_back(fz); }
    [[gnu::always_inline]] void own(const GrainArrays& a, std::size_t i, const GrainSums& g) const {
      if (!boundary[i]) return SerialSums::own(a, i, g);
      ng.set(i, -g.f);
      if constexpr (F::friction) nt.set(i, -g.tau);
    }
    /// +0 as the own sums of the chunk's boundary grains, before its loop.
    void clear_own(const std::vector<std::uint32_t>& grains) const {
      for (const std::uint32_t i : grains) {
        ng.set(i, Vec3::Zero());
        if constexpr (F::friction) nt.set(i, Vec3::Zero());
      }
    }
  };

  /// Adds every contact force and torque to f and tau (which hold gravity, see reset_force).
  ///
  /// Shape: most listed entries are not in contact, so the scan over a grain's list is a tight
  /// loop on plain doubles (distance test, touch-flag clearing). A contact found is written to
  /// the batch (engine/contact/batch.hpp) as which bodies touch; when the columns may not hold
  /// the next 8 grains' contacts (and after the last grain), every held contact is evaluated W per
  /// instruction, and the forces are then added grain by grain in list order (apply_batch), so
  /// the sums are the one-by-one loop's.
  ///
  /// Contact onsets: every list entry (and every grain for the cylinder) carries a touch flag,
  /// set while in contact. A contact found with its flag 0 is an onset (one increment of the
  /// species' counter); an entry found apart with its flag 1 has just separated: the flag and the
  /// tangential history are cleared together (a set history implies a set flag, so the apart
  /// path reads one byte instead of the 24-byte history).
  template <int W>
  [[gnu::always_inline]] void compute_forces() {
    SerialSums sums{{StepCounters{}, max_overlap_ratio_, max_approach_speed_}};
    find_longest_list();
    force_range<W>(0, p_.size(), sums, onsets_.data(), batch_);
    counters_ = sums.c;
    max_overlap_ratio_ = sums.max_ratio;
    max_approach_speed_ = sums.max_approach;
  }

  /// The force loop over the grains i0 <= i < i1 (their own list entries, wall and texture). S
  /// says where what is not grain i's own goes: SerialSums onto the partner grains and into the
  /// running sums, ChunkSums into per-entry buffers that gather_range adds in the serial order.
  template <int W, class S>
  [[gnu::always_inline]] void force_range(std::size_t i0, std::size_t i1, S& sums, ContactOnsets* __restrict onsets,
                                          ContactBatch& batch) {
    const double L = scene_.pipe.length, halfL = 0.5 * L, R = scene_.pipe_radius();
    // Raw array pointers: the arrays do not alias (a promise to the compiler).
    const double* __restrict px = p_.x.x();
    const double* __restrict py = p_.x.y();
    const double* __restrict pz = p_.x.z();
    const double* __restrict radius = p_.radius.data();
    const std::uint16_t* __restrict species = p_.species.data();
    const std::uint32_t ns = static_cast<std::uint32_t>(scene_.species.size());
    const std::uint32_t* __restrict start = nl_.start.data();
    const std::uint32_t* __restrict partner = nl_.partner.data();
    Vec3* __restrict spring = nl_.spring.data();
    std::uint8_t* __restrict touch = nl_.touch.data();
    std::uint8_t* __restrict wall_touch = p_.wall_touch.data();
    const GrainArrays a{std::as_const(p_.v).ptr(), std::as_const(p_.omega).ptr(), p_.f.ptr(), p_.tau.ptr()};
    // The columns as locals: their pointers stay in registers (or the stack) instead of being
    // reloaded from the batch after every store through a double*.
    ContactColumns pc = batch[ContactKind::Pair], wc = batch[ContactKind::Wall], tc = batch[ContactKind::Texture];
    // Grains in blocks of kScanBlock, the batch evaluated before a block whose entries might not
    // fit: at most `longest` pair or texture entries a grain (batch_room keeps the columns at least
    // twice kScanBlock * longest long).
    const std::size_t longest = batch_room(batch);
    if (pc.capacity != batch.capacity())
      pc = batch[ContactKind::Pair], wc = batch[ContactKind::Wall], tc = batch[ContactKind::Texture];
    const std::size_t full = pc.capacity - kScanBlock * longest;
    for (std::size_t i = i0; i < i1; ++i) {
      if ((i - i0) % kScanBlock == 0 && (pc.n > full || wc.n > full || tc.n > full)) flush<W>(sums, pc, wc, tc, a);
      const double xi = px[i], yi = py[i], zi = pz[i], ri = radius[i];
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        const double dx = xi - px[j], dy = yi - py[j];
        double dz = zi - pz[j];
        if (dz > halfL) dz -= L;
        else if (dz < -halfL) dz += L;
        const double rsum = F::poly ? ri + radius[j] : 2 * ri;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rsum * rsum) {
          if (touch[k]) {
            separate(touch[k], spring[k]);
            sums.apart(j, k);
          }
          continue;
        }
        if (!touch[k]) pair_onset(touch[k], i, j, onsets);
        const std::size_t q = pc.n++;
        pc.i[q] = static_cast<std::uint32_t>(i), pc.j[q] = j, pc.k[q] = k;
        if constexpr (F::poly) pc.prm[q] = species[i] * ns + species[j];
      }
      // Cylinder wall: contact when the distance from the axis rho > R - r.
      const double lim = R - ri;
      const double rho2 = xi * xi + yi * yi;
      if (rho2 > lim * lim) {
        if (!wall_touch[i]) fixed_onset(wall_touch[i], i, &ContactOnsets::wall, onsets);
        const std::size_t q = wc.n++;
        wc.i[q] = static_cast<std::uint32_t>(i);
        if constexpr (F::poly) wc.prm[q] = species[i];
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
          const std::size_t q = tc.n++;
          tc.i[q] = static_cast<std::uint32_t>(i), tc.k[q] = k;
          if constexpr (F::poly) tc.prm[q] = species[i];
        }
      }
    }
    flush<W>(sums, pc, wc, tc, a);
  }

  /// The most pair or texture entries of one grain in the current lists, found again after each
  /// build. Called where one thread runs (compute_forces, and before a step's chunks), so the
  /// chunks only read it.
  void find_longest_list() {
    if (longest_at_build_ != nl_.builds) find_longest_list_after_build();
  }
  /// The pass of find_longest_list, out of the step loop (it runs once per build).
  [[gnu::noinline]] void find_longest_list_after_build() {
    longest_at_build_ = nl_.builds;
    longest_ = 1;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      longest_ = std::max<std::size_t>(longest_, nl_.start[i + 1] - nl_.start[i]);
      if constexpr (F::texture) longest_ = std::max<std::size_t>(longest_, nl_.tstart[i + 1] - nl_.tstart[i]);
    }
  }
  /// The batch's columns made at least 2 kScanBlock times the longest list; returns that list's
  /// length (find_longest_list).
  std::size_t batch_room(ContactBatch& batch) const {
    batch.reserve(std::max<std::size_t>(256, 2 * kScanBlock * longest_));
    return longest_;
  }

  /// flush_batch at width W, through a noinline clone per width compiled for its instruction set:
  /// the scan's loop stays small and keeps its registers (inlined, the evaluation made it spill:
  /// scene A 1.78e8 against 2.20e8 particle-steps/s; docs/performance.md).
  template <int W, class S>
  [[gnu::always_inline]] void flush(S& sums, ContactColumns& pc, ContactColumns& wc, ContactColumns& tc,
                                    const GrainArrays& a) {
#ifdef PIPEFLOW_ONE_STEP_LOOP
    flush_sse2(sums, pc, wc, tc, a);
#else
    if constexpr (W == 8) flush_avx512(sums, pc, wc, tc, a);
    else if constexpr (W == 4) flush_avx2(sums, pc, wc, tc, a);
    else if constexpr (W == 2) flush_sse2(sums, pc, wc, tc, a);
    else flush_scalar(sums, pc, wc, tc, a);
#endif
  }
#define PIPEFLOW_FLUSH_ARGS S& sums, ContactColumns& pc, ContactColumns& wc, ContactColumns& tc, const GrainArrays& a
  template <class S>
  [[gnu::noinline, gnu::flatten]] void flush_sse2(PIPEFLOW_FLUSH_ARGS) { flush_batch<2>(sums, pc, wc, tc, a); }
#ifndef PIPEFLOW_ONE_STEP_LOOP
  template <class S>
  [[gnu::noinline, gnu::flatten]] void flush_scalar(PIPEFLOW_FLUSH_ARGS) { flush_batch<1>(sums, pc, wc, tc, a); }
  template <class S>
  __attribute__((target("avx2"), noinline, flatten)) void flush_avx2(PIPEFLOW_FLUSH_ARGS) {
    flush_batch<4>(sums, pc, wc, tc, a);
  }
  template <class S>
  __attribute__((target("avx512f"), noinline, flatten)) void flush_avx512(PIPEFLOW_FLUSH_ARGS) {
    flush_batch<8>(sums, pc, wc, tc, a);
  }
#endif
#undef PIPEFLOW_FLUSH_ARGS

  /// Evaluates every contact the columns hold, W per instruction, then adds the results as the
  /// one-by-one loop adds them (apply_batch), and empties the columns.
  template <int W, class S>
  [[gnu::always_inline]] void flush_batch(S& sums, ContactColumns& pc,
                                          ContactColumns& wc, ContactColumns& tc, const GrainArrays& a) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    static_assert(sizeof(TextureSphere) == 4 * sizeof(double) && offsetof(TextureSphere, radius) == 3 * sizeof(double));
    auto in = [&](std::vector<Vec3>& springs, const std::vector<Params>& coefs) {
      return BatchInputs<Params>{std::as_const(p_.x).ptr(), a.v, a.w, p_.radius.data(),
                                 reinterpret_cast<const double*>(nl_.texture().data()), nl_.tpartner.data(),
                                 reinterpret_cast<double*>(springs.data()), coefs.data(), dt_, scene_.pipe.length,
                                 scene_.pipe_radius()};
    };
    evaluate_batch<Law, ContactKind::Pair, W, F::friction, F::poly>(pc, in(nl_.spring, pair_));
    evaluate_batch<Law, ContactKind::Wall, W, F::friction, F::poly>(wc, in(p_.wall_spring, wall_));
    if constexpr (F::texture)
      evaluate_batch<Law, ContactKind::Texture, W, F::friction, F::poly>(tc, in(nl_.tspring, texture_params_));
    apply_batch(sums, pc, wc, tc, a);
  }

  /// The evaluated contacts, grain by grain (in slot order; a grain without contacts adds
  /// nothing): its pairs in list order (the reaction onto the partner as each comes), its wall
  /// contact, its texture contacts, then its own sums: the order of the one-by-one loop, so the
  /// same bits. Empties the columns.
  template <class S>
  [[gnu::always_inline]] void apply_batch(S& s, ContactColumns& pc, ContactColumns& wc, ContactColumns& tc,
                                          const GrainArrays& a) {
    pc.mark_end(), wc.mark_end(), tc.mark_end();
    std::size_t p = 0, w = 0, t = 0;
    for (;;) {
      const std::uint32_t i = std::min(std::min(pc.i[p], wc.i[w]), F::texture ? tc.i[t] : ContactColumns::kEnd);
      if (i == ContactColumns::kEnd) break;
      GrainSums g;
      for (; pc.i[p] == i; ++p) {
        const Vec3 force(pc.fx[p], pc.fy[p], pc.fz[p]);
        if constexpr (F::friction) {
          g.tau -= Vec3(pc.tx[p], pc.ty[p], pc.tz[p]);
          s.react(a, pc.j[p], pc.k[p], force, Vec3(pc.ux[p], pc.uy[p], pc.uz[p]));
        } else {
          s.react(a, pc.j[p], pc.k[p], force, Vec3::Zero());
        }
        g.f += force;
        ++s.c.pair_contacts;
        s.max_ratio = std::max(s.max_ratio, pc.ratio[p]);
        s.max_approach = std::max(s.max_approach, pc.approach[p]);
      }
      if (wc.i[w] == i) {
        apply_fixed(wc, w, g, s);
        ++s.c.wall_contacts;
        ++w;
      }
      if constexpr (F::texture) {
        for (; tc.i[t] == i; ++t) {
          apply_fixed(tc, t, g, s);
          ++s.c.texture_contacts;
        }
      }
      s.own(a, i, g);
    }
    pc.n = wc.n = tc.n = 0;
  }

  /// Contact q of a fixed body (cylinder or texture sphere) onto grain i's sums.
  template <class S>
  [[gnu::always_inline]] static void apply_fixed(const ContactColumns& c, std::size_t q, GrainSums& g, S& s) {
    s.max_approach = std::max(s.max_approach, c.approach[q]);
    const Vec3 force(c.fx[q], c.fy[q], c.fz[q]);
    if constexpr (F::friction) g.tau -= Vec3(c.tx[q], c.ty[q], c.tz[q]);
    g.f += force;
    s.fixed_force_z(force.z());
    s.max_ratio = std::max(s.max_ratio, c.ratio[q]);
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

  // ------------------------------------------------------------------ threads inside a run
  // The step on several threads (Engine::set_threads), with the serial step's bits: the grains are
  // cut into fixed chunks and the kick/drift pass and the force loop run chunk by chunk. Interior
  // grains are written by their own chunk in the serial order; what the serial loop adds to a
  // boundary grain (its pairs' reactions, then its own sums) is kept per slot and applied in that
  // order by the gather; what it sums over all grains (the wall's force along z, contact counts,
  // onsets, maxima) is reduced in chunk order (ChunkSums; docs/performance.md "Issue 16"). Every
  // pair of k with k as partner has i < k, so all its reactions come before k's own sums. The
  // chunking therefore changes no bit, whatever the thread count.

  /// One chunk's outputs; aligned so that two chunks never share a cache line.
  struct alignas(64) ChunkOut {
    StepSums sums{};
    std::vector<ContactOnsets> onsets;
    std::vector<double> fixed_fz;
    std::vector<std::uint32_t> boundary;  ///< the chunk's boundary grains, ascending
    std::vector<std::uint32_t> to_boundary;  ///< its list entries whose partner is a boundary grain
    ContactBatch batch;                      ///< the chunk's contacts awaiting evaluation
    RebuildCheck check;
  };

  /// Chunk bounds (multiples of 8 grains, so every chunk but the last keeps the arrays' 64-byte
  /// alignment), per-grain buffers, the per-entry reaction buffers and the partner lists.
  void prepare_chunks() {
    const std::size_t n = p_.size();
    const std::size_t nc = std::min<std::size_t>(static_cast<std::size_t>(threads_) * kChunksPerThread, (n + 7) / 8);
    bound_.assign(nc + 1, n);
    for (std::size_t c = 0; c < nc; ++c) bound_[c] = (n * c / nc) & ~std::size_t{7};
    chunks_.resize(nc);
    for (ChunkOut& o : chunks_) o.onsets.assign(scene_.species.size(), ContactOnsets{});
    own_f_.resize(n);
    own_tau_.resize(n);
    list_partners_of();
  }

  /// The boundary grains of each chunk and their slots: for every boundary grain k, the list
  /// entries whose partner is k, in list order, which is the order the serial loop subtracts
  /// their reactions from k. Redone after every list build (and at each advance(): serial steps
  /// do not keep the slots); every slot starts at +0.
  void list_partners_of() {
    const std::size_t n = p_.size();
    const std::uint32_t* partner = nl_.partner.data();
    // Boundary grains: partner of an entry listed by a grain of another chunk (several chunks
    // may mark one grain: the same value, stored atomically).
    boundary_.assign(n, 0);
    for_each_chunk([&](std::size_t c) {
      for (std::size_t k = nl_.start[bound_[c]]; k < nl_.start[bound_[c + 1]]; ++k) {
        const std::uint32_t j = partner[k];
        if (j < bound_[c] || j >= bound_[c + 1])
          std::atomic_ref<std::uint8_t>(boundary_[j]).store(1, std::memory_order_relaxed);
      }
    });
    // Per chunk: its boundary grains, and its entries whose partner is a boundary grain.
    for_each_chunk([&](std::size_t c) {
      ChunkOut& o = chunks_[c];
      o.boundary.clear();
      for (std::size_t i = bound_[c]; i < bound_[c + 1]; ++i)
        if (boundary_[i]) o.boundary.push_back(static_cast<std::uint32_t>(i));
      o.to_boundary.clear();
      for (std::size_t k = nl_.start[bound_[c]]; k < nl_.start[bound_[c + 1]]; ++k)
        if (boundary_[partner[k]]) o.to_boundary.push_back(static_cast<std::uint32_t>(k));
    });
    // Slots for those entries only (the others are written directly): a counting sort of them by
    // partner, in list order (chunk by chunk).
    in_start_.assign(n + 1, 0);
    for (const ChunkOut& o : chunks_)
      for (const std::uint32_t k : o.to_boundary) ++in_start_[partner[k] + 1];
    for (std::size_t i = 0; i < n; ++i) in_start_[i + 1] += in_start_[i];
    slot_.resize(nl_.partner.size());
    fill_.assign(in_start_.begin(), in_start_.end() - 1);
    for (const ChunkOut& o : chunks_)
      for (const std::uint32_t k : o.to_boundary) slot_[k] = fill_[partner[k]]++;
    reaction_.assign(in_start_[n], Reaction{Vec3::Zero(), Vec3::Zero()});
  }

  /// Runs body(c) for every chunk on the threads of the calling arena (engine/parallel.hpp).
  template <class Body>
  void for_each_chunk(const Body& body) {
    for_each_block(chunks_.size(), body);
  }

  /// advance() on chunks. One step is kick/drift, rebuild check, force loop (phase A: chunks in
  /// parallel), gather (phase B: chunks in parallel); the gather of one step and the kick/drift of
  /// the next touch the same grains only, so they run as one pass: two hand-offs per step.
  [[gnu::noinline]] void advance_parallel(std::int64_t steps) {
    prepare_chunks();
    switch (nl_.criterion) {
      case RebuildCriterion::BulkRelative: return advance_parallel_with<RebuildCriterion::BulkRelative>(steps);
      case RebuildCriterion::BulkRelativeTextured:
        return advance_parallel_with<RebuildCriterion::BulkRelativeTextured>(steps);
      case RebuildCriterion::Absolute: break;
    }
    advance_parallel_with<RebuildCriterion::Absolute>(steps);
  }

  template <RebuildCriterion C>
  void kick_drift_chunk(std::size_t c, double L) {
    chunks_[c].check = kick_drift_range<C>(bound_[c], bound_[c + 1], L);
  }

  template <RebuildCriterion C>
  void advance_parallel_with(std::int64_t steps) {
    if (steps <= 0) return;
    const double L = scene_.pipe.length;
    for_each_chunk([this, L](std::size_t c) { kick_drift_chunk<C>(c, L); });
    for (std::int64_t s = 0; s < steps; ++s) {
      RebuildCheck check = chunks_[0].check;
      for (std::size_t c = 1; c < chunks_.size(); ++c) check.merge(chunks_[c].check);
      if (check.needed<C>(nl_.skin(), L)) {
        nl_.rebuild(p_, chunks_.size(), step_ + 1);  // the serial build's lists (neighbors.hpp)
        list_partners_of();
      }
      const double fw_old = counters_.wall_force_z;
      find_longest_list();
      for_each_chunk([this](std::size_t c) { force_chunk_for_isa(c); });
      const bool next = s + 1 < steps;
      for_each_chunk([this, L, next](std::size_t c) {
        gather(chunks_[c].boundary);
        if (next) kick_drift_chunk<C>(c, L);  // the next step's opening pass on the same grains
      });
      reduce_chunks();
      wall_impulse_z_ += 0.5 * dt_ * (fw_old + counters_.wall_force_z);
      ++step_;
    }
  }

  /// The force loop over chunk c into its ChunkOut and the per-entry and per-grain buffers.
  template <int W>
  [[gnu::always_inline]] void force_chunk_body(std::size_t c) {
    ChunkOut& o = chunks_[c];
    o.fixed_fz.clear();
    std::fill(o.onsets.begin(), o.onsets.end(), ContactOnsets{});
    ChunkSums s{{StepCounters{}, max_overlap_ratio_, max_approach_speed_},
                reaction_.data(), slot_.data(), boundary_.data(), own_f_.ptr(), own_tau_.ptr(),
                &o.fixed_fz};
    s.clear_own(o.boundary);
    force_range<W>(bound_[c], bound_[c + 1], s, o.onsets.data(), o.batch);
    o.sums = s;
  }
  // flatten: every call inside inlined. Without it GCC left three of Eigen's assignment loops
  // out of line in the chunk's force loop once this file grew (a call per contact): the chunked
  // step on one thread cost +14 % / +12 % over the serial loop at 16,000 / 100,000 grains, and
  // +4.5 % / -0.5 % with it (BM_StepThreads; docs/performance.md, "The neighbour build on
  // threads"). Under ASan flatten doubled the compile (53 -> 109 s), so sanitizer builds, which
  // run the same code, go without. The widths are advance()'s.
#ifdef PIPEFLOW_ONE_STEP_LOOP
  void force_chunk_for_isa(std::size_t c) { force_chunk_body<2>(c); }
#else
  [[gnu::flatten]] void force_chunk_scalar(std::size_t c) { force_chunk_body<1>(c); }
  [[gnu::flatten]] void force_chunk_sse2(std::size_t c) { force_chunk_body<2>(c); }
  __attribute__((target("avx2"), flatten)) void force_chunk_avx2(std::size_t c) { force_chunk_body<4>(c); }
  __attribute__((target("avx512f"), flatten)) void force_chunk_avx512(std::size_t c) { force_chunk_body<8>(c); }
  /// The chunk's force loop compiled for the run's instruction set (one branch per chunk).
  void force_chunk_for_isa(std::size_t c) {
    switch (simd_) {
      case SimdIsa::Avx512: return force_chunk_avx512(c);
      case SimdIsa::Avx2: return force_chunk_avx2(c);
      case SimdIsa::Sse2: return force_chunk_sse2(c);
      case SimdIsa::Scalar: break;
    }
    force_chunk_scalar(c);
  }
#endif

  /// The boundary grains k of a chunk: the reactions in k's slots, in list order, then k's own
  /// sums: what the serial loop adds to f_k and tau_k, in its order (see ChunkSums for why no
  /// test is needed).
  void gather(const std::vector<std::uint32_t>& grains) {
    const Vec3Ptr<double> f = p_.f.ptr(), tau = p_.tau.ptr();
    const Reaction* __restrict reaction = reaction_.data();
    const Vec3Ptr<const double> ng = std::as_const(own_f_).ptr(), nt = std::as_const(own_tau_).ptr();
    const std::uint32_t* __restrict in_start = in_start_.data();
    for (const std::uint32_t k : grains) {
      double fx = f.x[k], fy = f.y[k], fz = f.z[k], tx = 0, ty = 0, tz = 0;
      if constexpr (F::friction) tx = tau.x[k], ty = tau.y[k], tz = tau.z[k];
      for (std::uint32_t q = in_start[k]; q < in_start[k + 1]; ++q) {
        const Reaction& r = reaction[q];
        fx -= r.f.x(), fy -= r.f.y(), fz -= r.f.z();
        if constexpr (F::friction) tx -= r.tau.x(), ty -= r.tau.y(), tz -= r.tau.z();
      }
      fx -= ng.x[k], fy -= ng.y[k], fz -= ng.z[k];
      f.x[k] = fx, f.y[k] = fy, f.z[k] = fz;
      if constexpr (F::friction) {
        tx -= nt.x[k], ty -= nt.y[k], tz -= nt.z[k];
        tau.x[k] = tx, tau.y[k] = ty, tau.z[k] = tz;
      }
    }
  }

  /// The chunks' sums in chunk order: counts and onsets (integers), maxima, and the fixed-body
  /// forces along z added one by one as the serial loop adds them.
  void reduce_chunks() {
    StepCounters sum{};
    double max_ratio = max_overlap_ratio_, max_approach = max_approach_speed_;
    for (const ChunkOut& o : chunks_) {
      sum.pair_contacts += o.sums.c.pair_contacts;
      sum.wall_contacts += o.sums.c.wall_contacts;
      sum.texture_contacts += o.sums.c.texture_contacts;
      for (double fz : o.fixed_fz) sum.wall_force_z += fz;
      max_ratio = std::max(max_ratio, o.sums.max_ratio);
      max_approach = std::max(max_approach, o.sums.max_approach);
      for (std::size_t sp = 0; sp < onsets_.size(); ++sp) {
        onsets_[sp].grain += o.onsets[sp].grain;
        onsets_[sp].wall += o.onsets[sp].wall;
        onsets_[sp].texture += o.onsets[sp].texture;
      }
    }
    counters_ = sum;
    max_overlap_ratio_ = max_ratio;
    max_approach_speed_ = max_approach;
  }

  std::vector<std::size_t> bound_;
  std::vector<ChunkOut> chunks_;
  Vec3Array own_f_, own_tau_;       ///< per grain: minus its own sums, or +0 (ChunkSums)
  std::vector<Reaction> reaction_;  ///< per slot
  std::vector<std::uint32_t> in_start_, slot_, fill_;
  std::vector<std::uint8_t> boundary_;  ///< per grain (ChunkSums)  ///< grain k's slots: in_start_[k] ..; entry k's slot

  std::vector<Params> pair_, wall_, texture_params_;
  NeighborList nl_;
  KickDriftFn kick_drift_[3];  ///< by RebuildCriterion; not used when simd_ is Scalar
  ContactBatch batch_;         ///< the serial loop's contacts awaiting evaluation
  std::int64_t longest_at_build_ = -1;  ///< the list build longest_ was found for
  std::size_t longest_ = 1;             ///< most pair or texture entries of one grain (find_longest_list)
  static constexpr std::size_t kScanBlock = 8;  ///< grains scanned between two tests of the batch's room
};

template <class Law, bool Texture>
std::unique_ptr<Engine> make_simulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture,
                                        double a_n, SimdIsa isa, bool friction, bool poly) {
  auto make = [&]<bool Fr, bool P>() -> std::unique_ptr<Engine> {
    return std::make_unique<Simulation<Law, Features<Texture, Fr, P>>>(scene, std::move(p), std::move(texture),
                                                                        a_n, isa);
  };
  if (friction) return poly ? make.template operator()<true, true>() : make.template operator()<true, false>();
  return poly ? make.template operator()<false, true>() : make.template operator()<false, false>();
}

}  // namespace pipeflow
