// ChunkedStep<Law, F>: the step on several threads (Engine::set_threads), with the serial step's
// bits. The grains are cut into fixed chunks, and the kick/drift pass and the force loop run chunk
// by chunk (Simulation::advance_chunked, engine/simulation.hpp, owns the step; this class
// prepares the chunks, runs the force loop on them and reduces what they found). Interior grains
// are written by their own chunk in the serial order; what the serial loop adds to a boundary
// grain (its pairs' reactions, then its own sums) is kept per slot and applied in that order by
// the gather; what it sums over all grains (the wall's force along z, contact counts, onsets,
// maxima) is reduced in chunk order (ChunkSums, engine/force_sums.hpp;
// docs/history/performance-log.md, "threads inside a run"). Every pair of k with k as partner has
// i < k, so all its reactions come before k's own sums. The chunking therefore changes no bit,
// whatever the thread count.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/force_loop.hpp"
#include "engine/parallel.hpp"

namespace pipeflow {

template <class Law, class F>
class ChunkedStep : public ForceLoop<Law, F> {
  using Base = ForceLoop<Law, F>;

 protected:
  using Base::Base;
  using Base::counters_, Base::max_approach_speed_, Base::max_overlap_ratio_, Base::nl_, Base::onsets_, Base::p_,
      Base::scene_, Base::simd_, Base::threads_;

  /// Chunk bounds (multiples of kVec3Pad grains, so every chunk but the last keeps the arrays'
  /// 64-byte alignment), per-grain buffers, the per-entry reaction buffers and the partner lists.
  void prepare_chunks() {
    const std::size_t n = p_.size();
    const std::size_t nc = std::min<std::size_t>(static_cast<std::size_t>(threads_) * kChunksPerThread,
                                                 (n + kVec3Pad - 1) / kVec3Pad);
    bound_.assign(nc + 1, n);
    for (std::size_t c = 0; c < nc; ++c) bound_[c] = (n * c / nc) & ~(kVec3Pad - 1);
    chunks_.resize(nc);
    for (ChunkOut& o : chunks_) o.onsets.assign(scene_.species.size(), ContactOnsets{});
    own_f_.resize(n);
    own_tau_.resize(n);
    list_partners_of();
  }

  /// Runs body(c) for every chunk on the threads of the calling arena (engine/parallel.hpp).
  template <class Body>
  void for_each_chunk(const Body& body) {
    for_each_block(chunks_.size(), body);
  }
  /// The grains of chunk c: chunk_begin(c) <= i < chunk_end(c).
  std::size_t chunk_begin(std::size_t c) const { return bound_[c]; }
  std::size_t chunk_end(std::size_t c) const { return bound_[c + 1]; }
  /// Chunk c's share of the rebuild criterion's reduction (its kick/drift pass writes it).
  RebuildCheck& chunk_check(std::size_t c) { return chunks_[c].check; }
  /// The whole reduction: the chunks' merged in chunk order.
  RebuildCheck merged_check() const {
    RebuildCheck check = chunks_[0].check;
    for (std::size_t c = 1; c < chunks_.size(); ++c) check.merge(chunks_[c].check);
    return check;
  }

  /// New lists, the serial build's (neighbors.hpp), built at step `built_at`, and the chunks'
  /// slots for them.
  void rebuild_lists(std::int64_t built_at) {
    nl_.rebuild(p_, chunks_.size(), built_at);
    list_partners_of();
  }

  /// The force loop on every chunk, in parallel, into its ChunkOut and the per-entry and
  /// per-grain buffers; each chunk's in the flattened clone of the run's width (IsaClone,
  /// engine/isa_dispatch.hpp, says why).
  void chunk_forces() {
    this->find_longest_list();
    for_each_chunk([this](std::size_t c) {
      with_step_isa<Inlining::Flatten>(simd_, [this, c]<int W> [[gnu::always_inline]] () { force_chunk<W>(c); });
    });
  }

  /// The boundary grains k of chunk c: the reactions in k's slots, in list order, then k's own
  /// sums: what the serial loop adds to f_k and tau_k, in its order (see ChunkSums for why no
  /// test is needed).
  void gather(std::size_t c) {
    const Vec3Ptr<double> f = p_.f.ptr(), tau = p_.tau.ptr();
    const Reaction* __restrict reaction = reaction_.data();
    const Vec3Ptr<const double> ng = std::as_const(own_f_).ptr(), nt = std::as_const(own_tau_).ptr();
    const std::uint32_t* __restrict in_start = in_start_.data();
    for (const std::uint32_t k : chunks_[c].boundary) {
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

 private:
  /// One chunk's outputs; aligned to 64 bytes (a cache line), so that two chunks never share one.
  struct alignas(64) ChunkOut {
    StepSums sums{};
    std::vector<ContactOnsets> onsets;
    std::vector<double> fixed_fz;
    std::vector<std::uint32_t> boundary;     ///< the chunk's boundary grains, ascending
    std::vector<std::uint32_t> to_boundary;  ///< its list entries whose partner is a boundary grain
    ContactBatch batch;                      ///< the chunk's contacts awaiting evaluation
    RebuildCheck check;
  };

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

  /// The force loop over chunk c at width W (its clone: chunk_forces).
  template <int W>
  [[gnu::always_inline]] void force_chunk(std::size_t c) {
    ChunkOut& o = chunks_[c];
    o.fixed_fz.clear();
    std::fill(o.onsets.begin(), o.onsets.end(), ContactOnsets{});
    ChunkSums<F> s{{StepCounters{}, max_overlap_ratio_, max_approach_speed_},
                   reaction_.data(), slot_.data(), boundary_.data(), own_f_.ptr(), own_tau_.ptr(),
                   &o.fixed_fz};
    s.clear_own(o.boundary);
    this->template force_range<W>(bound_[c], bound_[c + 1], s, o.onsets.data(), o.batch);
    o.sums = s;
  }

  std::vector<std::size_t> bound_;  ///< chunk c is grains bound_[c] .. bound_[c + 1] - 1
  std::vector<ChunkOut> chunks_;
  Vec3Array own_f_, own_tau_;       ///< per grain: minus its own sums, or +0 (ChunkSums)
  std::vector<Reaction> reaction_;  ///< per slot
  std::vector<std::uint32_t> in_start_;  ///< grain k's slots: in_start_[k] .. in_start_[k + 1] - 1
  std::vector<std::uint32_t> slot_;      ///< entry k's slot
  std::vector<std::uint32_t> fill_;      ///< the counting sort's next free slot of each grain
  std::vector<std::uint8_t> boundary_;   ///< per grain: 1 for a boundary grain (ChunkSums)
};

}  // namespace pipeflow
