// One body, compiled once per instruction set: with_isa(isa, [&]<int W> { ... }) runs the body at
// the width W of the run's instruction set, W doubles per register (engine/simd.hpp): 1 for the
// scalar reference, 2 for the x86-64 baseline SSE2, 4 for AVX2, 8 for AVX-512F. by_width is the
// one switch from an instruction set to its width, IsaClone<W> the one function per width that
// GCC's target attribute compiles for that width's set: the body is inlined into it, so its
// vector code uses that set's registers, and the CPU check that chose the run's set
// (simd_isa(), cpu_supports) keeps it off other CPUs. -ffp-contract=off keeps every clone's bits
// equal. The step loop, the chunk's force loop, the contact flush and the kick/drift pass all go
// through here; no other code maps an instruction set to its width.
#pragma once
#include "engine/simd.hpp"

namespace pipeflow {

/// pick.template operator()<W>() at the width W of `isa`. A run's set is chosen once, so the
/// branch is taken once per call (a step loop, a chunk, a kernel's choice), never per grain.
template <class Pick>
[[gnu::always_inline]] inline decltype(auto) by_width(SimdIsa isa, const Pick& pick) {
  switch (isa) {
    case SimdIsa::Avx512: return pick.template operator()<8>();
    case SimdIsa::Avx2: return pick.template operator()<4>();
    case SimdIsa::Sse2: return pick.template operator()<2>();
    case SimdIsa::Scalar: break;
  }
  return pick.template operator()<1>();
}

/// What a clone inlines besides the always-inline calls: what GCC's inliner chooses, or every
/// call (flatten).
enum class Inlining { Heuristic, Flatten };

/// Kernel::at<W>(args...) compiled for the instruction set of width W, one function per (width,
/// inlining, kernel): run (Inlining::Heuristic) and run_flat (Inlining::Flatten). The primary
/// template serves widths 1 and 2, which need no target attribute (the x86-64 baseline); 4 and 8
/// below carry theirs.
///
/// noinline: the caller keeps one call, and the scan around a contact flush stays small and keeps
/// its registers (inlined, the evaluation made the scan's loop spill;
/// docs/history/performance-log.md, "contact batches").
///
/// flatten, for the chunk's force loop and the contact flush: every call inside inlined (those
/// declared noinline excepted). Without it GCC left three of Eigen's assignment loops out of line
/// in the chunk's force loop once its file grew (a call per contact; BM_StepThreads,
/// docs/history/performance-log.md, "The neighbour build on threads").
/// Not for the serial step loops, which never had it: flattened, their scan reloaded the list
/// pointers and L/2 from the stack for every entry (slower), with nothing
/// left out of line to gain. tests/bench/inlining_check.sh checks a binary's clones for such calls.
template <int W>
struct IsaClone {
  template <class Kernel, class... A>
  [[gnu::noinline]] static auto run(A... a) { return Kernel::template at<W>(a...); }
  template <class Kernel, class... A>
  [[gnu::noinline, gnu::flatten]] static auto run_flat(A... a) { return Kernel::template at<W>(a...); }
};
template <>
struct IsaClone<4> {
  template <class Kernel, class... A>
  __attribute__((target("avx2"), noinline)) static auto run(A... a) { return Kernel::template at<4>(a...); }
  template <class Kernel, class... A>
  __attribute__((target("avx2"), noinline, flatten)) static auto run_flat(A... a) {
    return Kernel::template at<4>(a...);
  }
};
template <>
struct IsaClone<8> {
  template <class Kernel, class... A>
  __attribute__((target("avx512f"), noinline)) static auto run(A... a) { return Kernel::template at<8>(a...); }
  template <class Kernel, class... A>
  __attribute__((target("avx512f"), noinline, flatten)) static auto run_flat(A... a) {
    return Kernel::template at<8>(a...);
  }
};

/// The clone of Kernel at width W as a plain function pointer taking A... (a kernel chosen once
/// per run and called through the pointer).
template <int W, class Kernel, class... A>
inline constexpr auto isa_clone = &IsaClone<W>::template run<Kernel, A...>;

namespace isa_detail {
/// A generic lambda's operator()<W> as a kernel.
template <class Body>
struct LambdaKernel {
  template <int W>
  [[gnu::always_inline]] static auto at(const Body& body) { return body.template operator()<W>(); }
};
}  // namespace isa_detail

/// body.template operator()<W>() in the clone of width W (W known where it is called). The body
/// is a generic lambda marked always_inline, so that it is compiled inside the clone.
template <int W, Inlining I = Inlining::Heuristic, class Body>
[[gnu::always_inline]] inline auto at_width(const Body& body) {
  using Kernel = isa_detail::LambdaKernel<Body>;
  if constexpr (I == Inlining::Flatten) return IsaClone<W>::template run_flat<Kernel, const Body&>(body);
  else return IsaClone<W>::template run<Kernel, const Body&>(body);
}

/// body.template operator()<W>() in the clone of the width of `isa`.
template <Inlining I = Inlining::Heuristic, class Body>
[[gnu::always_inline]] inline auto with_isa(SimdIsa isa, const Body& body) {
  return by_width(isa, [&]<int W> [[gnu::always_inline]] () { return at_width<W, I>(body); });
}

/// with_isa for the step loops (the serial step, the chunk's force loop). Sanitizer builds define
/// PIPEFLOW_ONE_STEP_LOOP (engine/CMakeLists.txt): the body then runs inline at W = 2 whatever
/// the instruction set (its width-1 tails included), since the clones differ only in width and
/// encodings (the Release suite tests them against each other), compiling four instrumented
/// copies of 16 force loops was most of CI's sanitizer build, and under ASan flatten doubled a
/// variant file's compile (53 -> 109 s). The kick/drift kernels keep every width there.
template <Inlining I = Inlining::Heuristic, class Body>
[[gnu::always_inline]] inline auto with_step_isa(SimdIsa isa, const Body& body) {
#ifdef PIPEFLOW_ONE_STEP_LOOP
  (void)isa;
  return body.template operator()<2>();
#else
  return with_isa<I>(isa, body);
#endif
}

/// The width that a part of the step asked for at width W runs at: W, or 2 in sanitizer builds
/// (with_step_isa), where the contact flush has its width-2 clone only.
#ifdef PIPEFLOW_ONE_STEP_LOOP
template <int W>
inline constexpr int step_width = 2;
#else
template <int W>
inline constexpr int step_width = W;
#endif

}  // namespace pipeflow
