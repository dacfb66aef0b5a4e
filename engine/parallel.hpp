// for_each_block: one fork-join phase over fixed blocks on the calling TBB arena, the one way
// the engine runs work on several threads inside a run (the step's chunks, the neighbour build's
// blocks). What a block computes must not depend on which thread runs it or when: the callers
// cut their work into blocks whose results are combined in block order afterwards.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace pipeflow {

namespace detail {
/// The phase ordering TBB gives, stated for ThreadSanitizer (see for_each_block).
inline std::atomic<std::uint64_t> phase_start{0}, phase_end{0};
}  // namespace detail

/// Runs body(b) for b = 0 .. blocks - 1 and returns when all have run; with one block, on the
/// calling thread without a hand-off.
///
/// isolate: a thread waiting for this phase's blocks takes no other work meanwhile (no other
/// run's task, whose end it would then wait for). simple_partitioner: one task per block.
///
/// phase_start and phase_end state the ordering TBB gives for ThreadSanitizer, which cannot see
/// it inside the uninstrumented libtbb: the caller's release on phase_start before the phase,
/// each block's acquire of it; each block's release on phase_end, the caller's acquire after. No
/// block acquires what another block releases, so two blocks of one phase stay unordered for
/// TSan and a race between them is reported (scripts/sanitize.sh thread). The block's closure is
/// built before the release, so that a block reads nothing of the caller's before its acquire.
/// (A few atomic operations per phase; no cost that measures.)
template <class Body>
void for_each_block(std::size_t blocks, const Body& body) {
  if (blocks == 1) return body(std::size_t{0});
  const auto block = [&body](std::size_t b) {
    detail::phase_start.load(std::memory_order_acquire);
    body(b);
    detail::phase_end.fetch_add(1, std::memory_order_release);
  };
  detail::phase_start.fetch_add(1, std::memory_order_release);
  tbb::this_task_arena::isolate(
      [&] { tbb::parallel_for(std::size_t{0}, blocks, block, tbb::simple_partitioner{}); });
  detail::phase_end.load(std::memory_order_acquire);
}

/// Bounds of `blocks` nearly equal ranges of [0, n): block b is [bound(b), bound(b + 1)).
inline std::size_t block_bound(std::size_t n, std::size_t blocks, std::size_t b) {
  return b >= blocks ? n : n * b / blocks;
}

}  // namespace pipeflow
