// The kick/drift pass of the fused velocity-Verlet step over component arrays, vectorised across
// grains (engine/simd.hpp): one function per (instruction set, friction, rebuild criterion),
// chosen once per run. Simulation::kick_drift_scalar is the reference it is tested against
// (tests/engine/kick_drift_test.cpp): the same bits at every width.
#pragma once
#include <cstddef>

#include "engine/neighbors.hpp"
#include "engine/simd.hpp"

namespace pipeflow {

/// The arrays of the pass (each of n elements; distinct, non-overlapping).
struct KickDriftArrays {
  double *x, *y, *z;        ///< position [m], z wrapped into [0, L)
  double *vx, *vy, *vz;     ///< half-step velocity v_{n-1/2} [m/s]
  double *fx, *fy, *fz;     ///< force [N]; reset to gravity (0, 0, -m g)
  double *wx, *wy, *wz;     ///< half-step angular velocity [rad/s] (friction only)
  double *tx, *ty, *tz;     ///< torque [N m]; reset to 0 (friction only)
  const double *x0, *y0, *z0;  ///< position at the last list build [m]
  const double* inv_mass;      ///< [1/kg]
  const double* inv_inertia;   ///< [1/(kg m^2)]
  const double* mass;          ///< [kg]
  std::size_t n;
};

/// For every grain: v += dt F/m, (friction: w += dt tau/I, tau = 0), F = (0, 0, -m g),
/// x += dt v, z back into [0, L), and the displacement since the last build fed to the
/// criterion's reduction. Returns that reduction.
using KickDriftFn = RebuildCheck (*)(const KickDriftArrays& a, double dt, double length);

/// The pass compiled for `isa` (Scalar: width 1 of the same code).
KickDriftFn kick_drift_kernel(SimdIsa isa, bool friction, RebuildCriterion criterion);

}  // namespace pipeflow
