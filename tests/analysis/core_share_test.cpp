// The core share (analysis/core_share.hpp) on synthetic radial maps with known answers: both
// species spread evenly over their reachable discs (the share is its random value), small grains all
// outside the core (share 0), a hand-computed share, and random labels over fixed grains, whose
// spread must be the stated noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "analysis/core_share.hpp"
#include "synthetic_radial.hpp"

namespace pipeflow::analysis {
namespace {

// D/d = 8 with 2.4 and 1.2 mm grains: R = 9.6 mm, core radius R - 2 d_large = 4.8 mm (w < 1/4),
// reach 8.4 mm (large) and 9.0 mm (small); 64 bins in rho^2, so w = 1/4 is a bin edge.
constexpr double kR = 0.0096, kL = 0.25, kDs = 0.0012, kDl = 0.0024;
constexpr int kBins = 64;
const CoreGeometry kGeometry{kR, kL, kDs, kDl};
constexpr double kWCore = 0.25;
const double kWSmall = std::pow((kR - kDs / 2) / kR, 2), kWLarge = std::pow((kR - kDl / 2) / kR, 2);
constexpr double kVs = kDs * kDs * kDs, kVl = kDl * kDl * kDl;

void add_row(DensityMap& m, const std::vector<double>& w) { synthetic::add_radial_row(m, w, kR, kL, kBins); }
std::vector<double> even(int n, double lo, double hi) { return synthetic::evenly(n, lo, hi); }

CoreShare one_row(const std::vector<double>& small, const std::vector<double>& large) {
  DensityMap a, b;
  add_row(a, small);
  add_row(b, large);
  return core_share_at(a, b, 0, kGeometry);
}

TEST(CoreShare, UniformPlacementIsTheRandomValue) {
  // 8,000 small and 1,000 large grains (equal solid volumes), each even over its reachable disc:
  // f_s = 0.25 / kWSmall, f_l = 0.25 / kWLarge of each in the core, so c = c_random =
  // v_s 8000 f_s / (v_s 8000 f_s + v_l 1000 f_l). Tolerance 1e-3: evenly spaced points, O(1/N).
  const CoreShare c = one_row(even(8000, 0, kWSmall), even(1000, 0, kWLarge));
  const double fs = kWCore / kWSmall, fl = kWCore / kWLarge;
  const double expected = kVs * 8000 * fs / (kVs * 8000 * fs + kVl * 1000 * fl);
  EXPECT_NEAR(c.random, expected, 1e-12);  // from the totals alone
  EXPECT_NEAR(c.share, expected, 1e-3);
}

TEST(CoreShare, SmallGrainsOutsideTheCoreGiveZeroAndAHandValue) {
  // All small grains beyond w = 1/4: no small grain in the core.
  EXPECT_NEAR(one_row(even(8000, kWCore, kWSmall), even(1000, 0, kWLarge)).share, 0.0, 1e-12);
  // 800 small grains in the core (even over w < 1/4) and the rest outside; large grains even over
  // their disc (1000 x 0.25 / 0.5625 = 444.4 in the core): c = 800 v_s / (800 v_s + 444.4 v_l).
  std::vector<double> small = even(800, 0, kWCore), out = even(7200, kWCore, kWSmall);
  small.insert(small.end(), out.begin(), out.end());
  const double nl = 1000 * kWCore / kWLarge;
  EXPECT_NEAR(one_row(small, even(1000, 0, kWLarge)).share, 800 * kVs / (800 * kVs + nl * kVl), 1e-3);
}

TEST(CoreShare, RandomLabelsSpreadAsTheNoise) {
  // Fixed grains, labels at random: n = 400 grains in the core, each small with the probability
  // p the totals give; the rest of each species outside. Over 4,000 rows the standard deviation
  // of c must be the stated noise: to 5 % (the sd's own sampling error is 1/sqrt(2 x 4000) = 1.1 %,
  // the noise's first-order (delta-method) error is O(1/n)).
  constexpr int kNs = 8000, kNl = 1000, kCore = 400, kRows = 4000;
  const double fs = kWCore / kWSmall, fl = kWCore / kWLarge;
  const double p = kNs * fs / (kNs * fs + kNl * fl);
  std::mt19937 rng(17);
  std::bernoulli_distribution small_label(p);
  DensityMap a, b;
  for (int r = 0; r < kRows; ++r) {
    int ks = 0;
    for (int k = 0; k < kCore; ++k) ks += small_label(rng) ? 1 : 0;
    std::vector<double> sw = even(ks, 0, kWCore), lw = even(kCore - ks, 0, kWCore);
    const auto so = even(kNs - ks, kWCore, kWSmall), lo = even(kNl - (kCore - ks), kWCore, kWLarge);
    sw.insert(sw.end(), so.begin(), so.end());
    lw.insert(lw.end(), lo.begin(), lo.end());
    add_row(a, sw);
    add_row(b, lw);
  }
  double s = 0, ss = 0, noise = 0;
  for (int r = 0; r < kRows; ++r) {
    const CoreShare c = core_share_at(a, b, r, kGeometry);
    s += c.share, ss += c.share * c.share, noise += c.noise;
  }
  const double mean = s / kRows, sd = std::sqrt((ss - kRows * mean * mean) / (kRows - 1));
  EXPECT_NEAR(sd / (noise / kRows), 1.0, 0.05);
}

TEST(CoreShare, NoCoreAtFourDiameters) {
  // D/d = 4: R - 2 d_large = 0, no core.
  DensityMap a, b;
  add_row(a, even(100, 0, 0.5));
  add_row(b, even(100, 0, 0.5));
  const CoreShare c = core_share_at(a, b, 0, {2 * kDl, kL, kDs, kDl});
  EXPECT_TRUE(std::isnan(c.share));
  EXPECT_TRUE(std::isnan(c.random));
}

}  // namespace
}  // namespace pipeflow::analysis
