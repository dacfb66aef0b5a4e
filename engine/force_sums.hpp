// The force loop's sums policy (engine/force_loop.hpp): where what a contact adds goes when it is
// not grain i's own. SerialSums, one thread: straight onto the partner grain and into the running
// sums. ChunkSums, a chunk of grains on one of several threads (engine/chunked_step.hpp): what
// other chunks may also write is kept per list entry and per grain, and added afterwards in the
// serial loop's order, so that the bits are the serial loop's.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/engine.hpp"
#include "engine/vec3_array.hpp"

namespace pipeflow {

/// What the force loop accumulates for grain i.
struct GrainSums {
  Vec3 f = Vec3::Zero(), tau = Vec3::Zero();  ///< contact force and torque on grain i (some contact acted on it)
};
/// What a contact reads and writes of the grains, as component pointers taken once per force
/// evaluation (locals of the loop after inlining, so never reloaded).
struct GrainArrays {
  Vec3Ptr<const double> v, w;
  Vec3Ptr<double> f, tau;
};
/// What the force loop accumulates for the whole step.
struct StepSums {
  StepCounters c;
  double max_ratio;
  double max_approach;  ///< fastest overlap rate d(xi)/dt of any contact [m/s]
};

/// One thread: the reaction of a pair goes straight onto grain j, a fixed body's force along z
/// into the running sum, grain i's own sums onto i once its contacts are done (own() is called
/// for the grains some contact touched only).
template <class F>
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
/// slots are contiguous, in list order) and its own sums per grain, and the chunked step's gather
/// applies them afterwards in the serial loop's order. A fixed body's force along z goes into the
/// chunk's sequence (ChunkedStep::reduce_chunks). So the bits do not depend on the chunks or the
/// threads.
///
/// The gather needs no test: a slot holds +0 while its entry is apart (zeroed at the list build
/// and when the entry separates), and x - (+0) is x for every double x, -0 included. The own
/// sums are kept negated, -g when some contact touched i, else +0 (set before the chunk's loop,
/// which then writes the touched grains' only), and subtracted: f - (-g) is
/// f + g exactly (IEEE negation is exact), and f - (+0) is f, where adding an untouched +0 would
/// turn a -0 into +0.
template <class F>
struct ChunkSums : StepSums {
  Reaction* reaction;               ///< per slot: the reaction on the partner grain
  const std::uint32_t* slot;        ///< per list entry: its slot
  const std::uint8_t* boundary;     ///< per grain: 1 for a boundary grain
  Vec3Ptr<double> ng, nt;           ///< per boundary grain: minus its own force and torque sums, or +0
  std::vector<double>* fixed_fz;    ///< the chunk's fixed-body forces along z, in loop order
  [[gnu::always_inline]] void react(const GrainArrays& a, std::uint32_t j, std::uint32_t k, const Vec3& force,
                                    const Vec3& torque_j) const {
    if (!boundary[j]) return SerialSums<F>::react(a, j, k, force, torque_j);
    Reaction& r = reaction[slot[k]];
    r.f = force;
    if constexpr (F::friction) r.tau = torque_j;
  }
  void apart(std::uint32_t j, std::uint32_t k) const {
    if (boundary[j]) reaction[slot[k]] = Reaction{Vec3::Zero(), Vec3::Zero()};
  }
  void fixed_force_z(double fz) { fixed_fz->push_back(fz); }
  [[gnu::always_inline]] void own(const GrainArrays& a, std::size_t i, const GrainSums& g) const {
    if (!boundary[i]) return SerialSums<F>::own(a, i, g);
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

}  // namespace pipeflow
