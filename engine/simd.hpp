// SIMD across grains: W doubles per register through GCC's generic vector types, and which
// instruction set a run uses.
//
// A kernel is written once as an always-inline template over the width W and compiled into one
// function per instruction set with GCC's target attribute (W = 2 for the x86-64 baseline SSE2,
// 4 for AVX2, 8 for AVX-512F); the run picks one at start from what the CPU reports. The
// default build therefore runs on any x86-64 and uses the wide units where they exist. Every
// lane does the scalar path's operations in the scalar path's order, and the build contracts no
// multiply-add (-ffp-contract=off), so all widths give the same bits (tests/engine/simd_test.cpp).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // the wide types only cross always-inline calls

namespace pipeflow {

/// The instruction sets a grain loop is compiled for (widths 1, 2, 4 and 8 doubles).
enum class SimdIsa { Scalar = 0, Sse2 = 1, Avx2 = 2, Avx512 = 3 };

/// Name as in PIPEFLOW_SIMD ("scalar", "sse2", "avx2", "avx512").
std::string to_string(SimdIsa isa);
/// The widest set this CPU runs, capped by the environment variable PIPEFLOW_SIMD if set (one
/// of the names above; anything else throws std::invalid_argument naming the variable and its
/// value). Read once per process.
SimdIsa simd_isa();
/// Whether this CPU runs `isa` (Scalar and Sse2 always).
bool cpu_supports(SimdIsa isa);

namespace simd {

template <int W>
struct Pack {
  typedef double type __attribute__((vector_size(8 * W)));
};
template <>
struct Pack<1> {
  typedef double type;
};
/// W doubles in one register (W = 1: a plain double, the scalar tail of a vector loop).
template <int W>
using Vd = typename Pack<W>::type;

template <int W>
[[gnu::always_inline]] inline Vd<W> load(const double* p) {
  Vd<W> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <int W>
[[gnu::always_inline]] inline void store(double* p, Vd<W> v) {
  std::memcpy(p, &v, sizeof v);
}
template <int W>
[[gnu::always_inline]] inline Vd<W> splat(double a) {
  return Vd<W>{} + a;
}
/// Lane-wise a > b ? a : b and a < b ? a : b (as std::max / std::min lane by lane).
template <int W>
[[gnu::always_inline]] inline Vd<W> max(Vd<W> a, Vd<W> b) {
  return b > a ? b : a;
}
template <int W>
[[gnu::always_inline]] inline Vd<W> min(Vd<W> a, Vd<W> b) {
  return b < a ? b : a;
}
/// Lane-wise square root. With -fno-math-errno (CMakeLists.txt) the lane loop is one
/// vsqrtpd at the instruction set the caller is compiled for; IEEE square roots are correctly
/// rounded, so every width gives the scalar std::sqrt's bits.
template <int W>
[[gnu::always_inline]] inline Vd<W> sqrt(Vd<W> a) {
  if constexpr (W == 1) {
    return std::sqrt(a);
  } else {
    Vd<W> r;
    for (int l = 0; l < W; ++l) r[l] = std::sqrt(a[l]);
    return r;
  }
}
/// Lane-wise |a| (the sign bit cleared, as std::fabs: |-0| = +0).
template <int W>
[[gnu::always_inline]] inline Vd<W> abs(Vd<W> a) {
  if constexpr (W == 1) {
    return std::fabs(a);
  } else {
    typedef long long Bits __attribute__((vector_size(8 * W)));
    return (Vd<W>)((Bits)a & ~(Bits{} + static_cast<long long>(1ULL << 63)));
  }
}
/// Lane-wise m ? a : b for a comparison result m (bool at W = 1, a lane mask above).
template <class M, class T>
[[gnu::always_inline]] inline T select(M m, T a, T b) {
  return m ? a : b;
}

/// Largest and smallest lane (first lane kept on ties and NaN, as the lane-wise max/min).
template <int W, class Better>
[[gnu::always_inline]] inline double hbest(Vd<W> a, Better better) {
  if constexpr (W == 1) {
    return a;
  } else {
    double m = a[0];
    for (int l = 1; l < W; ++l) m = better(a[l], m) ? a[l] : m;
    return m;
  }
}
template <int W>
[[gnu::always_inline]] inline double hmax(Vd<W> a) {
  return hbest<W>(a, [](double x, double m) { return x > m; });
}
template <int W>
[[gnu::always_inline]] inline double hmin(Vd<W> a) {
  return hbest<W>(a, [](double x, double m) { return x < m; });
}

}  // namespace simd
}  // namespace pipeflow

#pragma GCC diagnostic pop
