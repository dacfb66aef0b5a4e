// Simulation<Law, Features>: the velocity-Verlet integrator, which owns the step: kick/drift,
// the rebuild check, the forces (ForceLoop, engine/force_loop.hpp), the wall impulse. One thread
// steps with the serial sums; several step on chunks of grains (ChunkedStep,
// engine/chunked_step.hpp), with the same bits. Features a scene does not use are compiled out
// (engine/features.hpp): the template is chosen once per run by make_engine(), never branched per
// pair. Each step loop is compiled once per instruction set (with_step_isa,
// engine/isa_dispatch.hpp).
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "engine/chunked_step.hpp"
#include "engine/engine.hpp"
#include "engine/kernels/kick_drift.hpp"
#include "engine/simulation_factory.hpp"

namespace pipeflow {

template <class Law, class F>
class Simulation final : public ChunkedStep<Law, F> {
  using Base = ChunkedStep<Law, F>;
  using Base::counters_, Base::dt_, Base::nl_, Base::p_, Base::scene_, Base::simd_, Base::step_, Base::texture_,
      Base::wall_impulse_z_;

 public:
  Simulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture, double a_n,
             SimdIsa isa = simd_isa())
      : Base(scene, std::move(p), std::move(texture), a_n, isa),
        kick_drift_{kick_drift_kernel(isa, F::friction, RebuildCriterion::Absolute),
                    kick_drift_kernel(isa, F::friction, RebuildCriterion::BulkRelative),
                    kick_drift_kernel(isa, F::friction, RebuildCriterion::BulkRelativeTextured)} {
    double rmax = 0;
    for (const auto& s : scene_.species) rmax = std::max(rmax, 0.5 * s.diameter);
    nl_.configure({scene_.pipe_radius(), scene_.pipe.length, rmax, first_neighbor_skin(scene_), skin_rule(scene_)},
                  texture_);
    // Grain pairs follow the motion relative to the bulk; a texture list, the absolute motion.
    nl_.criterion = texture_.empty() ? RebuildCriterion::BulkRelative : RebuildCriterion::BulkRelativeTextured;
    nl_.build(p_);
    for (std::size_t i = 0; i < p_.size(); ++i) reset_force(i);
    this->template compute_forces<1>();
    // Stored velocities are half-step velocities v_{n-1/2} (see step()); start from v_0 - dt/2 a_0.
    const double h = 0.5 * dt_;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] -= (h * p_.inv_mass[i]) * p_.f[i];
      if constexpr (F::friction) p_.omega[i] -= (h * p_.inv_inertia[i]) * p_.tau[i];
    }
  }

  /// `steps` steps: on the run's threads in chunks, or serially, each loop in its instruction
  /// set's clone (engine/isa_dispatch.hpp).
  void advance(std::int64_t steps) override {
    if (this->threads_used() > 1) return advance_chunked(steps);
    with_step_isa(simd_, [&]<int W> [[gnu::always_inline]] () {
      for (std::int64_t s = 0; s < steps; ++s) step<W>();
    });
  }

  EngineVariant variant() const override {
    return {scene_.contact_model, F::texture, F::friction, F::poly};
  }

 private:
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
    this->template compute_forces<W>();
    end_step(fw_old);
  }

  /// The wall's impulse along z over the step, the trapezoid of its force before (fw_old [N]) and
  /// after, and the step counted.
  void end_step(double fw_old) {
    wall_impulse_z_ += 0.5 * dt_ * (fw_old + counters_.wall_force_z);
    ++step_;
  }

  /// step() on chunks. One step is kick/drift, rebuild check, force loop (phase A: chunks in
  /// parallel), gather (phase B: chunks in parallel); the gather of one step and the kick/drift of
  /// the next touch the same grains only, so they run as one pass: two hand-offs per step.
  [[gnu::noinline]] void advance_chunked(std::int64_t steps) {
    this->prepare_chunks();
    switch (nl_.criterion) {
      case RebuildCriterion::BulkRelative: return advance_chunked_with<RebuildCriterion::BulkRelative>(steps);
      case RebuildCriterion::BulkRelativeTextured:
        return advance_chunked_with<RebuildCriterion::BulkRelativeTextured>(steps);
      case RebuildCriterion::Absolute: break;
    }
    advance_chunked_with<RebuildCriterion::Absolute>(steps);
  }

  template <RebuildCriterion C>
  void advance_chunked_with(std::int64_t steps) {
    if (steps <= 0) return;
    const double L = scene_.pipe.length;
    this->for_each_chunk([this, L](std::size_t c) { kick_drift_chunk<C>(c, L); });
    for (std::int64_t s = 0; s < steps; ++s) {
      if (this->merged_check().template needed<C>(nl_.skin(), L)) this->rebuild_lists(step_ + 1);
      const double fw_old = counters_.wall_force_z;
      this->chunk_forces();
      const bool next = s + 1 < steps;
      this->for_each_chunk([this, L, next](std::size_t c) {
        this->gather(c);
        if (next) kick_drift_chunk<C>(c, L);  // the next step's opening pass on the same grains
      });
      this->reduce_chunks();
      end_step(fw_old);
    }
  }

  template <RebuildCriterion C>
  void kick_drift_chunk(std::size_t c, double L) {
    this->chunk_check(c) = kick_drift_range<C>(this->chunk_begin(c), this->chunk_end(c), L);
  }

  /// The kick/drift pass and the rebuild criterion's test on its reduction. The criterion is
  /// fixed for the run: one branch per step, none per grain. (Not inlined into step: the force
  /// loop is then compiled once per instruction set, not once per criterion as well; that cut
  /// the variant files' compile 3x, and ASan's most of all.)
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

  /// Weight of a grain of mass m [kg]: f = (0, 0, -m g) [N].
  static Vec3 gravity_force(double m) { return Vec3(0, 0, -kGravity * m); }

  /// Force and torque of grain i before contacts: gravity only.
  void reset_force(std::size_t i) {
    p_.f[i] = gravity_force(p_.mass[i]);
    if constexpr (F::friction) p_.tau[i].setZero();
  }

  KickDriftFn kick_drift_[3];  ///< by RebuildCriterion; not used when simd_ is Scalar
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
