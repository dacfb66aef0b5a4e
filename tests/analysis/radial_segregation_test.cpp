// The radial segregation index S_r = <u>_small - <u>_large, u = rho^2 / (R - r)^2, and its
// random-mixture floor, on synthetic states with known answers: mixed, small grains at the wall,
// small grains on the axis, and random mixtures (Monte Carlo against the floor).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/radial_segregation.hpp"
#include "synthetic_radial.hpp"

namespace pipeflow::analysis {
namespace {

// The paper's binary at D/d = 5: R = 6 mm, grains of 2.4 and 1.8 mm, L = 1 m; 25 bins as the
// engine records them (ceil(4 (R/d_ref)^2), engine/observers.cpp).
constexpr double kR = 0.006, kL = 1.0;
constexpr double kReachLarge = kR - 0.0012, kReachSmall = kR - 0.0009;
constexpr int kBins = 25;

void add_row(DensityMap& m, const std::vector<double>& w) { synthetic::add_radial_row(m, w, kR, kL, kBins); }
std::vector<double> even(int n, double lo, double hi) { return synthetic::evenly(n, lo, hi); }

RadialSegregation of_rows(const std::vector<double>& small, const std::vector<double>& large) {
  DensityMap a, b;
  add_row(a, small);
  add_row(b, large);
  const RadialGeometry g{kR, kL, kReachSmall, kReachLarge};
  const RadialSeries s = radial_segregation_series(a, b, g, 0.0);
  return {s.index[0], s.random[0]};
}

const double kWSmall = kReachSmall * kReachSmall / (kR * kR);  // 0.7225: largest w of a small grain
const double kWLarge = kReachLarge * kReachLarge / (kR * kR);  // 0.64

TEST(RadialSegregation, MixedStateGivesZeroAndTheUniformFloor) {
  // Each species spread evenly over the disc its centre can reach (the initial state): u is
  // uniform on [0, 1] for both, S_r = 0. Tolerance 1e-3: the binned mean of 2000 evenly spaced
  // points is exact to O(1/N) within each bin (the cut bin included).
  const int ns = 2000, nl = 1000;
  const RadialSegregation s = of_rows(even(ns, 0, kWSmall), even(nl, 0, kWLarge));
  EXPECT_NEAR(s.index, 0.0, 1e-3);
  // Floor: sigma_u^2 = 1/12 (uniform u), sd = sqrt(N/(N-1) (1/Ns + 1/Nl) / 12), floor = sqrt(2/pi) sd.
  // Tolerance 1 %: binning with Sheppard's correction reproduces the variance of a uniform density.
  const double n = ns + nl;
  const double expected = std::sqrt(2 / std::numbers::pi * n / (n - 1) * (1.0 / ns + 1.0 / nl) / 12);
  EXPECT_NEAR(s.random, expected, 0.01 * expected);
}

TEST(RadialSegregation, SmallGrainsAtTheWall) {
  // Small grains evenly over the annulus w in [0.48, 0.7225] (0.48 = 12 bins, a bin edge), large
  // ones over the disc w in [0, 0.32] (8 bins). u = w / w_reach is uniform on each range:
  // <u>_small = (0.48 / 0.7225 + 1) / 2, <u>_large = (0.32 / 0.64) / 2 = 0.25.
  const RadialSegregation s = of_rows(even(3000, 0.48, kWSmall), even(1500, 0, 0.32));
  const double expected = 0.5 * (0.48 / kWSmall + 1) - 0.25;  // = 0.5822
  EXPECT_NEAR(s.index, expected, 1e-3);
  EXPECT_GT(s.index, 50 * s.random);  // far above the floor
}

TEST(RadialSegregation, SmallGrainsOnTheAxis) {
  // The reverse: small over w in [0, 0.32], large over the annulus [0.40, 0.64] (10 bins).
  // <u>_small = (0.32 / 0.7225) / 2, <u>_large = (0.40 / 0.64 + 1) / 2.
  const RadialSegregation s = of_rows(even(3000, 0, 0.32), even(1500, 0.40, kWLarge));
  const double expected = 0.5 * 0.32 / kWSmall - 0.5 * (0.40 / 0.64 + 1);  // = -0.5910
  EXPECT_NEAR(s.index, expected, 1e-3);
  EXPECT_LT(s.index, -50 * s.random);
}

TEST(RadialSegregation, RandomMixtureSitsAtItsFloor) {
  // 2000 random states: every grain uniform in the disc its centre can reach (w = U w_reach),
  // 600 small and 300 large. Expected: <S_r> = 0 and <|S_r|> = floor. Tolerances: the mean of
  // S_r within 4 standard errors (sd / sqrt(2000)); <|S_r|> within 6 % of the floor (the standard
  // error of a mean of |S_r| over 2000 draws is 0.6 sd / sqrt(2000) = 1.7 % of the floor; the
  // remainder covers the normal approximation).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0, 1);
  const int trials = 2000, ns = 600, nl = 300;
  double sum = 0, sum_abs = 0, sum_floor = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> a, b;
    for (int i = 0; i < ns; ++i) a.push_back(u01(rng) * kWSmall);
    for (int i = 0; i < nl; ++i) b.push_back(u01(rng) * kWLarge);
    const RadialSegregation s = of_rows(a, b);
    sum += s.index;
    sum_abs += std::fabs(s.index);
    sum_floor += s.random;
  }
  const double floor = sum_floor / trials, sd = floor / std::sqrt(2 / std::numbers::pi);
  EXPECT_NEAR(sum / trials, 0.0, 4 * sd / std::sqrt(trials));
  EXPECT_NEAR(sum_abs / trials, floor, 0.06 * floor);
}

TEST(RadialSegregation, MomentsOfOneBinAndEmptyMaps) {
  // Two grains in bin 3 of 25: w at the bin centre 3.5 / 25, variance = Sheppard's width^2 / 12.
  DensityMap m;
  add_row(m, {3.2 / 25, 3.9 / 25});
  const RadialMoments r = radial_moments(m, 0, kL);
  EXPECT_NEAR(r.count, 2.0, 1e-12);
  EXPECT_NEAR(r.mean_w, 3.5 / 25, 1e-12);
  EXPECT_NEAR(r.var_w, 1.0 / (25.0 * 25.0 * 12.0), 1e-15);
  // No grain of one species: undefined (NaN), not an error.
  DensityMap empty;
  add_row(empty, {});
  const RadialGeometry g{kR, kL, kReachSmall, kReachLarge};
  const RadialSeries s = radial_segregation_series(m, empty, g, 0.0);
  EXPECT_TRUE(std::isnan(s.index[0]));
  EXPECT_TRUE(std::isnan(s.index_mean));
}

}  // namespace
}  // namespace pipeflow::analysis
