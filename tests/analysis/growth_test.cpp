// "Segregation that grows": the last-third-over-floor ratio and the batch-means slope with its
// error, on series with known answers (a random mixture at its floor, a linear growth, correlated
// noise whose error bars must cover zero as often as they claim).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/growth.hpp"
#include "analysis/segregation.hpp"

namespace pipeflow::analysis {
namespace {

std::vector<double> times(int n, double dt) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(i * dt);
  return t;
}

TEST(Growth, LastThirdOverFloorOfAStep) {
  // 0.5 for the first two thirds, 1.5 for the last third, floor 0.5: ratio 3 exactly. The window
  // starts at t = 0.3 s (rows 30..119, last third rows 90..119).
  const auto t = times(120, 0.01);
  std::vector<double> v(120, 0.5), f(120, 0.5);
  for (int i = 90; i < 120; ++i) v[static_cast<std::size_t>(i)] = 1.5;
  EXPECT_NEAR(last_third_over_floor(t, v, f, 0.3), 3.0, 1e-12);
  // A window starting at the beginning: rows 80..119 (ceil(120/3) = 40 rows), 30 of them at 1.5.
  EXPECT_NEAR(last_third_over_floor(t, v, f, 0.0), (10 * 0.5 + 30 * 1.5) / (40 * 0.5), 1e-12);
  EXPECT_TRUE(std::isnan(last_third_over_floor(t, v, f, 5.0)));  // empty window
}

TEST(Growth, RandomMixtureSitsAtTheFloorWithoutTrend) {
  // Every row a fresh random mixture (300 + 600 grains over 20 cells, as the VFD floor test):
  // VFD / floor about 1 (the floor is good to 10 %, segregation_test.cpp; 0.994 at this seed) and
  // no trend: the slope within 3 of its standard errors of 0 (a 0.3 % false-alarm rate for an
  // honest error; at this seed the slopes are -0.25 sd for VFD and 0.13 sd for Lacey).
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> cell(0, 19);
  const auto t = times(1000, 0.002);
  std::vector<double> vfd, floor, lacey, s2, s2r;
  for (std::size_t r = 0; r < t.size(); ++r) {
    std::vector<double> a(20, 0.0), b(20, 0.0);
    for (int i = 0; i < 300; ++i) a[static_cast<std::size_t>(cell(rng))] += 1;
    for (int i = 0; i < 600; ++i) b[static_cast<std::size_t>(cell(rng))] += 1;
    const Segregation s = segregation_of_counts(a, b);
    vfd.push_back(s.vfd);
    floor.push_back(s.vfd_random);
    lacey.push_back(s.lacey);
    s2.push_back(s.lacey_variance);
    s2r.push_back(s.lacey_variance_random);
  }
  EXPECT_NEAR(last_third_over_floor(t, vfd, floor, 0.0), 1.0, 0.1);
  // Lacey's variance over its exact floor: the mean of 334 rows, each s^2 / E[s^2] with relative
  // sd sqrt(2 / 19) (chi-square with C - 1 = 19 degrees of freedom): standard error 1.8 %; 6 %
  // (0.983 at this seed).
  EXPECT_NEAR(last_third_over_floor(t, s2, s2r, 0.0), 1.0, 0.06);
  for (const auto* y : {&vfd, &lacey}) {
    const Trend tr = batch_trend(t, *y, 0.0);
    EXPECT_EQ(tr.batches, 10);
    EXPECT_GT(tr.stderr_, 0);
    EXPECT_LT(std::fabs(tr.slope), 3 * tr.stderr_) << tr.slope << " +- " << tr.stderr_;
  }
}

TEST(Growth, LinearGrowthIsRecovered) {
  // y = 0.05 + 0.02 t [1/s] plus white noise of sd 0.005 over 2 s (2000 samples). The slope of
  // batch means has the error sd / sqrt(per batch) / sqrt(sum (t_b - <t>)^2) = 0.005 / sqrt(200)
  // / sqrt(3.3) = 1.9e-4: the fit is within 4 of its own standard errors, and that error within a
  // factor 2 of this value (an 8-dof estimate of a standard deviation is good to ~25 %).
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.005);
  const auto t = times(2000, 0.001);
  std::vector<double> y;
  for (double x : t) y.push_back(0.05 + 0.02 * x + noise(rng));
  const Trend tr = batch_trend(t, y, 0.0);
  EXPECT_NEAR(tr.slope, 0.02, 4 * tr.stderr_);
  double sxx = 0;
  for (int b = 0; b < 10; ++b) sxx += std::pow((b + 0.5) * 0.2 - 1.0, 2);  // batch centres, 0.2 s each
  const double expected = 0.005 / std::sqrt(200.0) / std::sqrt(sxx);
  EXPECT_GT(tr.stderr_, 0.5 * expected);
  EXPECT_LT(tr.stderr_, 2.0 * expected);
  // A noiseless line: exact slope, zero error.
  std::vector<double> line;
  for (double x : t) line.push_back(1 - 0.3 * x);
  const Trend exact = batch_trend(t, line, 0.5);
  EXPECT_NEAR(exact.slope, -0.3, 1e-12);
  EXPECT_NEAR(exact.stderr_, 0.0, 1e-12);
}

TEST(Growth, ErrorCoversZeroForCorrelatedNoise) {
  // AR(1) noise with correlation time 20 samples (phi = exp(-1/20)) and no trend, 2000 samples:
  // batches of 200 samples are nearly independent, so |slope| <= 2 stderr should hold in ~92 % of
  // series (Student t with 8 degrees of freedom: P(|t| <= 2) = 0.919). 400 series: the fraction's
  // standard error is 1.4 %; accepted 0.86-0.97 (0.90 at this seed). (The naive per-sample
  // least-squares error is sqrt(2 tau) ~ 6x too small for such a series: it would cover zero in
  // ~25 % of them.)
  std::mt19937 rng(21);
  std::normal_distribution<double> z(0, 1);
  const double phi = std::exp(-1.0 / 20);
  const auto t = times(2000, 0.001);
  int covered = 0;
  const int series = 400;
  for (int s = 0; s < series; ++s) {
    std::vector<double> y;
    double x = z(rng);
    for (std::size_t i = 0; i < t.size(); ++i) {
      x = phi * x + std::sqrt(1 - phi * phi) * z(rng);
      y.push_back(x);
    }
    const Trend tr = batch_trend(t, y, 0.0);
    covered += std::fabs(tr.slope) <= 2 * tr.stderr_;
  }
  const double fraction = static_cast<double>(covered) / series;
  EXPECT_GT(fraction, 0.86);
  EXPECT_LT(fraction, 0.97);
}

TEST(Growth, ShortSeries) {
  const auto t = times(5, 0.1);
  const std::vector<double> y = {1, 2, 3, 4, 5};
  const Trend tr = batch_trend(t, y, 0.0);  // 2 batches of 2 samples (the oldest one dropped)
  EXPECT_EQ(tr.batches, 2);
  EXPECT_NEAR(tr.slope, 10.0, 1e-9);
  EXPECT_TRUE(std::isnan(tr.stderr_));  // 2 points: no residual degrees of freedom
  EXPECT_TRUE(std::isnan(batch_trend(t, y, 1.0).slope));  // no sample in the window
}

}  // namespace
}  // namespace pipeflow::analysis
