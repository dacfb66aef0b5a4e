// The wall-layering control (analysis/layering.hpp) on synthetic single-species profiles with
// known answers: <u> of a species spread evenly over its reachable disc (1/2), of a layered profile
// with half its grains in a band at the wall (a hand value), the combination of two such profiles
// against the S_r of a mixture made of exactly those profiles (the same number: no excess), and a
// mixture whose small grains moved further towards the wall (a known excess).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/batch_means.hpp"
#include "analysis/layering.hpp"
#include "analysis/radial_segregation.hpp"
#include "synthetic_radial.hpp"

namespace pipeflow::analysis {
namespace {

// Campaign (a)'s pipe: R = 6 mm, L = 1 m, grains of 2.4 and 1.2 mm (reach 4.8 and 5.4 mm), 36 bins
// in rho^2 as the engine records them (ceil(4 (R / d_ref)^2) with d_ref = 2.4 mm is 25; 36 makes the
// band edges below fall on bin edges: width 0.0278 in w).
constexpr double kR = 0.006, kL = 1.0, kReachLarge = 0.0048, kReachSmall = 0.0054;
constexpr int kBins = 36;
const double kWLarge = kReachLarge * kReachLarge / (kR * kR);  // 0.64
const double kWSmall = kReachSmall * kReachSmall / (kR * kR);  // 0.81

void add_row(DensityMap& m, const std::vector<double>& w) { synthetic::add_radial_row(m, w, kR, kL, kBins); }
std::vector<double> even(int n, double lo, double hi) { return synthetic::evenly(n, lo, hi); }

/// Half the grains even over [0, reach_w], half in the band [band_lo, reach_w] at the wall.
std::vector<double> layered(int n, double reach_w, double band_lo) {
  std::vector<double> w = even(n / 2, 0.0, reach_w), band = even(n / 2, band_lo, reach_w);
  w.insert(w.end(), band.begin(), band.end());
  return w;
}

DensityMap rows_of(const std::vector<double>& w, int rows = 5) {
  DensityMap m;
  for (int r = 0; r < rows; ++r) add_row(m, w);
  return m;
}

Estimate window_u(const DensityMap& m, double reach) {
  const MeanEstimate e = batch_means(mean_u_series(m, kR, reach, kL));
  return {e.mean, e.stderr_};
}

// Tolerance 1e-3 throughout: 2,000-3,000 evenly spaced points in bins of equal area give the
// continuum mean to O(1/N) (radial_segregation_test.cpp uses the same bound).
constexpr double kTol = 1e-3;

TEST(Layering, EvenProfileHasHalfAndABandMovesItOut) {
  EXPECT_NEAR(window_u(rows_of(even(2000, 0, kWLarge)), kReachLarge).value, 0.5, kTol);
  // Band w in [0.72, 0.81] = u in [8/9, 1] (bin edges at multiples of 1/36): mean u of the layered
  // small grains = 1/2 (1/2) + 1/2 (17/18) = 13/18.
  EXPECT_NEAR(window_u(rows_of(layered(3000, kWSmall, 0.72)), kReachSmall).value, 13.0 / 18, kTol);
}

TEST(Layering, TheCombinationIsTheIndexOfTheMixtureOfTheTwoProfiles) {
  const DensityMap small = rows_of(layered(3000, kWSmall, 0.72)), large = rows_of(even(2000, 0, kWLarge));
  const Estimate layer = layering_index(window_u(small, kReachSmall), window_u(large, kReachLarge));
  EXPECT_NEAR(layer.value, 13.0 / 18 - 0.5, kTol);  // 2/9
  // A mixture whose species have exactly these profiles: its S_r is the layering index, E_r = 0.
  const RadialSeries mix = radial_segregation_series(small, large, {kR, kL, kReachSmall, kReachLarge}, 0.0);
  const Estimate excess = excess_segregation({mix.index_mean, 0.0}, layer);
  EXPECT_NEAR(excess.value, 0.0, 1e-12);
  // Small grains that went further out in the mixture (band from w = 0.76: u in [0.938, 1], mean
  // u = 1/4 + (0.76/0.81 + 1)/4 = 0.7346): the excess is that shift.
  const DensityMap moved = rows_of(layered(3000, kWSmall, 0.76));
  const RadialSeries mix2 = radial_segregation_series(moved, large, {kR, kL, kReachSmall, kReachLarge}, 0.0);
  EXPECT_NEAR(excess_segregation({mix2.index_mean, 0.0}, layer).value, (0.76 / 0.81 - 0.72 / 0.81) / 4, kTol);
}

TEST(Layering, ErrorsAddInQuadrature) {
  const Estimate layer = layering_index({0.7, 0.003}, {0.5, 0.004});
  EXPECT_DOUBLE_EQ(layer.value, 0.7 - 0.5);
  EXPECT_DOUBLE_EQ(layer.stderr_, 0.005);
  const Estimate e = excess_segregation({0.3, 0.012}, layer);
  EXPECT_DOUBLE_EQ(e.value, 0.3 - 0.2);
  EXPECT_DOUBLE_EQ(e.stderr_, 0.013);
}

TEST(Layering, RowsWithoutGrainsAreNaN) {
  DensityMap m = rows_of(even(100, 0, kWLarge), 2);
  add_row(m, {});
  const auto u = mean_u_series(m, kR, kReachLarge, kL);
  ASSERT_EQ(u.size(), 3u);
  EXPECT_TRUE(std::isfinite(u[0]));
  EXPECT_TRUE(std::isnan(u[2]));
}

}  // namespace
}  // namespace pipeflow::analysis
