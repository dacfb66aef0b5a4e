// The vectorised kick/drift pass (engine/kernels/kick_drift.cpp) at every width this CPU runs,
// against the pass written out here one grain and one component at a time. Expected: the same
// bits, because each lane does the scalar operations in the scalar order and nothing is
// contracted into a multiply-add; the rebuild reduction is a max/min, exact in any order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "engine/kernels/kick_drift.hpp"
#include "engine/types.hpp"
#include "engine/vec3_array.hpp"

namespace pipeflow {
namespace {

constexpr double kL = 0.05;  // pipe length [m]

struct State {
  Vec3Array x, v, f, w, tau, x0;
  std::vector<double> inv_mass, inv_inertia, mass;

  explicit State(std::size_t n, unsigned seed) : x(n), v(n), f(n), w(n), tau(n), x0(n) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < n; ++i) {
      // Every third grain sits at the periodic seam (z within 1e-6 m of 0 or L) moving across it.
      const bool seam = i % 3 == 0;
      const double z = seam ? (i % 2 ? kL - 1e-7 : 1e-7) : 0.5 * kL * (1 + u(rng));
      x[i] = Vec3(0.004 * u(rng), 0.004 * u(rng), z);
      v[i] = Vec3(0.1 * u(rng), 0.1 * u(rng), seam ? (i % 2 ? 2.0 : -2.0) : u(rng));
      f[i] = Vec3(1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng));
      w[i] = Vec3(50 * u(rng), 50 * u(rng), 50 * u(rng));
      tau[i] = Vec3(1e-7 * u(rng), 1e-7 * u(rng), 1e-7 * u(rng));
      // Build position: near, or across the seam from, the current one.
      double z0 = z + 1e-4 * u(rng);
      if (i % 5 == 0) z0 = z0 > 0.5 * kL ? z0 - kL + 2e-4 : z0 + kL - 2e-4;
      x0[i] = Vec3(x[i].x() + 1e-4 * u(rng), x[i].y() + 1e-4 * u(rng), z0);
      mass.push_back(5e-4 * (1.5 + u(rng)));
      inv_mass.push_back(1 / mass.back());
      inv_inertia.push_back(1 / (0.4 * mass.back() * 1e-5 * (1.5 + u(rng))));
    }
  }
  KickDriftArrays arrays() {
    return {x.x(),  x.y(),  x.z(),  v.x(),   v.y(),   v.z(),   f.x(),   f.y(),
            f.z(),  w.x(),  w.y(),  w.z(),   tau.x(), tau.y(), tau.z(), x0.x(),
            x0.y(), x0.z(), inv_mass.data(), inv_inertia.data(), mass.data(), x.size()};
  }
};

/// The pass for one grain on plain doubles, as in the step's formulas (simulation.hpp).
RebuildCheck reference_pass(State& s, double dt, bool friction, RebuildCriterion c) {
  RebuildCheck check;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      s.v.component(k)[i] = s.v.component(k)[i] + (dt * s.inv_mass[i]) * s.f.component(k)[i];
      if (friction) {
        s.w.component(k)[i] = s.w.component(k)[i] + (dt * s.inv_inertia[i]) * s.tau.component(k)[i];
        s.tau.component(k)[i] = 0;
      }
      s.f.component(k)[i] = k == 2 ? -kGravity * s.mass[i] : 0.0;
      s.x.component(k)[i] = s.x.component(k)[i] + dt * s.v.component(k)[i];
    }
    double& z = s.x.z()[i];
    if (z >= kL) z -= kL;
    else if (z < 0) z += kL;
    Vec3 d(s.x.x()[i] - s.x0.x()[i], s.x.y()[i] - s.x0.y()[i], z - s.x0.z()[i]);
    if (d.z() > 0.5 * kL) d.z() -= kL;
    else if (d.z() < -0.5 * kL) d.z() += kL;
    if (c == RebuildCriterion::Absolute) check.add<RebuildCriterion::Absolute>(d);
    else if (c == RebuildCriterion::BulkRelative) check.add<RebuildCriterion::BulkRelative>(d);
    else check.add<RebuildCriterion::BulkRelativeTextured>(d);
  }
  return check;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(KickDrift, EveryWidthGivesTheScalarBitsIncludingTailsAndTheSeam) {
  const double dt = 5e-7;
  int compared = 0;
  for (SimdIsa isa : {SimdIsa::Scalar, SimdIsa::Sse2, SimdIsa::Avx2, SimdIsa::Avx512}) {
    if (!cpu_supports(isa)) continue;
    for (bool friction : {false, true})
      for (RebuildCriterion c : {RebuildCriterion::Absolute, RebuildCriterion::BulkRelative,
                                 RebuildCriterion::BulkRelativeTextured})
        // n = 0 .. 19: every tail length 0 .. W-1 for W up to 8, with zero, one and two full blocks.
        for (std::size_t n = 0; n < 20; ++n) {
          State a(n, 7 + static_cast<unsigned>(n)), b(n, 7 + static_cast<unsigned>(n));
          const RebuildCheck got = kick_drift_kernel(isa, friction, c)(a.arrays(), dt, kL);
          const RebuildCheck want = reference_pass(b, dt, friction, c);
          const std::string at = to_string(isa) + (friction ? " friction" : "") + " n=" + std::to_string(n);
          EXPECT_TRUE(a.x == b.x && a.v == b.v && a.f == b.f && a.w == b.w && a.tau == b.tau) << at;
          EXPECT_TRUE(same_bits(got.max_r2, want.max_r2)) << at;
          EXPECT_TRUE(same_bits(got.max_z, want.max_z)) << at;
          EXPECT_TRUE(same_bits(got.min_z, want.min_z)) << at;
          EXPECT_TRUE(same_bits(got.max_abs2, want.max_abs2)) << at;
          for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(a.x.z()[i] >= 0 && a.x.z()[i] < kL) << at;
          ++compared;
        }
  }
  EXPECT_GE(compared, 2 * 2 * 3 * 20);  // at least the scalar and SSE2 widths ran
}

TEST(KickDrift, AWrongKernelIsCaughtByTheComparison) {
  // The comparison above can fail: a pass with another dt differs from the reference.
  State a(9, 3), b(9, 3);
  kick_drift_kernel(SimdIsa::Sse2, true, RebuildCriterion::Absolute)(a.arrays(), 5e-7, kL);
  reference_pass(b, 5e-7 * (1 + 1e-12), true, RebuildCriterion::Absolute);
  EXPECT_FALSE(a.x == b.x && a.v == b.v);
}

}  // namespace
}  // namespace pipeflow
