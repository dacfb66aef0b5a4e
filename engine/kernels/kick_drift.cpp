#include "engine/kernels/kick_drift.hpp"

#include "engine/isa_dispatch.hpp"
#include "engine/types.hpp"

#pragma GCC diagnostic ignored "-Wpsabi"  // wide types only cross always-inline calls

namespace pipeflow {
namespace {

using simd::Vd;

/// Running reduction of RebuildCheck over W lanes.
template <int W>
struct Reduction {
  Vd<W> r2 = simd::splat<W>(0.0);
  Vd<W> zmax = simd::splat<W>(-RebuildCheck::kFar), zmin = simd::splat<W>(RebuildCheck::kFar);
  Vd<W> abs2 = simd::splat<W>(0.0);
};

/// Grains i .. i+W-1 (the scalar path's operations, lane by lane, in its order).
template <int W, bool Friction, RebuildCriterion C>
[[gnu::always_inline]] inline void block(const KickDriftArrays& a, std::size_t i, Vd<W> dt, Vd<W> L,
                                         Vd<W> halfL, Reduction<W>& red) {
  using simd::load;
  using simd::store;
  const Vd<W> zero = simd::splat<W>(0.0);
  // v_{n+1/2} = v_{n-1/2} + (dt / m) F_n [m/s]
  const Vd<W> k = dt * load<W>(a.inv_mass + i);
  const Vd<W> vx = load<W>(a.vx + i) + k * load<W>(a.fx + i);
  const Vd<W> vy = load<W>(a.vy + i) + k * load<W>(a.fy + i);
  const Vd<W> vz = load<W>(a.vz + i) + k * load<W>(a.fz + i);
  store<W>(a.vx + i, vx);
  store<W>(a.vy + i, vy);
  store<W>(a.vz + i, vz);
  if constexpr (Friction) {
    // w_{n+1/2} = w_{n-1/2} + (dt / I) tau_n [rad/s]; tau starts again from 0.
    const Vd<W> q = dt * load<W>(a.inv_inertia + i);
    store<W>(a.wx + i, load<W>(a.wx + i) + q * load<W>(a.tx + i));
    store<W>(a.wy + i, load<W>(a.wy + i) + q * load<W>(a.ty + i));
    store<W>(a.wz + i, load<W>(a.wz + i) + q * load<W>(a.tz + i));
    store<W>(a.tx + i, zero);
    store<W>(a.ty + i, zero);
    store<W>(a.tz + i, zero);
  }
  // F_{n+1} starts from the weight (0, 0, -m g) [N].
  store<W>(a.fx + i, zero);
  store<W>(a.fy + i, zero);
  store<W>(a.fz + i, simd::splat<W>(-kGravity) * load<W>(a.mass + i));
  // x_{n+1} = x_n + dt v_{n+1/2} [m], z back into [0, L).
  const Vd<W> x = load<W>(a.x + i) + dt * vx;
  const Vd<W> y = load<W>(a.y + i) + dt * vy;
  Vd<W> z = load<W>(a.z + i) + dt * vz;
  z = z >= L ? z - L : (z < zero ? z + L : z);
  store<W>(a.x + i, x);
  store<W>(a.y + i, y);
  store<W>(a.z + i, z);
  // Displacement since the last build, z by minimum image.
  const Vd<W> dx = x - load<W>(a.x0 + i), dy = y - load<W>(a.y0 + i);
  Vd<W> dz = z - load<W>(a.z0 + i);
  dz = dz > halfL ? dz - L : (dz < -halfL ? dz + L : dz);
  if constexpr (C == RebuildCriterion::Absolute) {
    red.r2 = simd::max<W>(red.r2, dx * dx + dy * dy + dz * dz);
  } else {
    const Vd<W> r2 = dx * dx + dy * dy;
    red.r2 = simd::max<W>(red.r2, r2);
    red.zmax = simd::max<W>(red.zmax, dz);
    red.zmin = simd::min<W>(red.zmin, dz);
    if constexpr (C == RebuildCriterion::BulkRelativeTextured) red.abs2 = simd::max<W>(red.abs2, r2 + dz * dz);
  }
}

/// The whole pass at width W: full blocks, then the last n mod W grains one by one.
template <int W, bool Friction, RebuildCriterion C>
[[gnu::always_inline]] inline RebuildCheck pass(const KickDriftArrays& a, double dt, double length) {
  // A local copy: stores through the arrays cannot change it, so its pointers are never reloaded.
  const KickDriftArrays arr = a;
  Reduction<W> red;
  const Vd<W> vdt = simd::splat<W>(dt), vL = simd::splat<W>(length), vh = simd::splat<W>(0.5 * length);
  std::size_t i = 0;
  if constexpr (W > 1)
    for (; i + W <= arr.n; i += W) block<W, Friction, C>(arr, i, vdt, vL, vh, red);
  Reduction<1> tail;
  for (; i < arr.n; ++i) block<1, Friction, C>(arr, i, dt, length, 0.5 * length, tail);
  RebuildCheck check;
  // max and min are exact, so the order in which lanes are combined does not matter.
  check.max_r2 = std::max(simd::hmax<W>(red.r2), tail.r2);
  check.max_z = std::max(simd::hmax<W>(red.zmax), tail.zmax);
  check.min_z = std::min(simd::hmin<W>(red.zmin), tail.zmin);
  check.max_abs2 = std::max(simd::hmax<W>(red.abs2), tail.abs2);
  return check;
}

/// The pass as a kernel of engine/isa_dispatch.hpp: one clone per instruction set, whose target
/// attribute lets GCC use that set's registers for the inlined pass (W doubles each); the CPU
/// check in kick_drift_kernel keeps it off other CPUs.
template <bool Fr, RebuildCriterion C>
struct Pass {
  template <int W>
  [[gnu::always_inline]] static RebuildCheck at(const KickDriftArrays& a, double dt, double L) {
    return pass<W, Fr, C>(a, dt, L);
  }
};

template <bool Fr, RebuildCriterion C>
KickDriftFn choose(SimdIsa isa) {
  return by_width(isa, []<int W>() -> KickDriftFn {
    return isa_clone<W, Pass<Fr, C>, const KickDriftArrays&, double, double>;
  });
}

template <bool Fr>
KickDriftFn choose(SimdIsa isa, RebuildCriterion c) {
  switch (c) {
    case RebuildCriterion::Absolute: return choose<Fr, RebuildCriterion::Absolute>(isa);
    case RebuildCriterion::BulkRelative: return choose<Fr, RebuildCriterion::BulkRelative>(isa);
    case RebuildCriterion::BulkRelativeTextured: return choose<Fr, RebuildCriterion::BulkRelativeTextured>(isa);
  }
  return choose<Fr, RebuildCriterion::Absolute>(isa);
}

}  // namespace

KickDriftFn kick_drift_kernel(SimdIsa isa, bool friction, RebuildCriterion criterion) {
  if (!cpu_supports(isa)) isa = SimdIsa::Scalar;
  return friction ? choose<true>(isa, criterion) : choose<false>(isa, criterion);
}

}  // namespace pipeflow
