// Finite differences of the fundamental diagram and the texture frequency.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fundamental.hpp"
#include "analysis/texture_frequency.hpp"

namespace pipeflow::analysis {
namespace {

TEST(Fundamental, LinearDiagramHasConstantSlope) {
  // Non-uniform grid, q = 3 phi + 1, lambda = 2650 * A * phi.
  const double A = 1.13e-4;
  std::vector<FundamentalPoint> p;
  for (double phi : {0.3, 0.05, 0.1, 0.2, 0.45}) p.push_back({phi, 3 * phi + 1, 2650 * A * phi});
  const auto rows = fundamental_diagram(p);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_DOUBLE_EQ(rows.front().phi, 0.05);  // sorted
  for (const auto& r : rows) {
    EXPECT_NEAR(r.dq_dphi, 3.0, 1e-9);
    EXPECT_NEAR(r.c_kin, 3.0 / (2650 * A), 1e-6);
    EXPECT_EQ(r.direction, 1);
  }
}

TEST(Fundamental, CentralDifferencesAreExactForAParabolaInside) {
  const std::vector<double> x = {0.1, 0.15, 0.3, 0.35, 0.5};
  std::vector<double> y;
  for (double v : x) y.push_back(v * (0.6 - v));  // maximum at 0.3: forward below, backward above
  const auto d = finite_difference(x, y);
  for (std::size_t i = 1; i + 1 < x.size(); ++i) EXPECT_NEAR(d[i], 0.6 - 2 * x[i], 1e-12);
  std::vector<FundamentalPoint> p;
  for (std::size_t i = 0; i < x.size(); ++i) p.push_back({x[i], y[i], x[i]});
  const auto rows = fundamental_diagram(p);
  EXPECT_EQ(rows[1].direction, 1);
  EXPECT_EQ(rows[3].direction, -1);
  EXPECT_TRUE(std::isnan(finite_difference({1.0}, {2.0})[0]));
}

TEST(TextureFrequency, TurnsTimesBulkSpeedOverLength) {
  // 20 helix turns in 1 m, 0.06 kg moving with q = 0.03 kg/s: u = 0.5 m/s, f = 10 / s.
  const double u = bulk_speed(0.03, 0.06, 1.0);
  EXPECT_NEAR(u, 0.5, 1e-12);
  EXPECT_NEAR(texture_frequency(20, u, 1.0), 10.0, 1e-12);
  EXPECT_EQ(texture_frequency(0, u, 1.0), 0.0);
}

}  // namespace
}  // namespace pipeflow::analysis
