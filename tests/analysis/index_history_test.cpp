// Index series from t = 0 (analysis/index_history.hpp) on synthetic series with known answers: an
// exponential build-up of known time constant, a flat series (no build-up), a linear growth (both
// slopes), and white noise, whose rate of false "grows" must be the Student-t tail the growth rule
// promises (docs/reproduction.md quotes it as the hits chance alone gives).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/index_history.hpp"

namespace pipeflow::analysis {
namespace {

// A campaign (a) run's sampling: 5 s at 0.002 s, window from 1 s.
constexpr int kSamples = 2500;
constexpr double kInterval = 0.002, kWindow = 1.0;

std::vector<double> times() {
  std::vector<double> t;
  for (int i = 0; i < kSamples; ++i) t.push_back((i + 1) * kInterval);
  return t;
}

TEST(IndexHistory, BuildUpTimeOfAnExponentialApproach) {
  // X(t) = A (1 - exp(-t / tau)) + noise (sd 0.1 A): the e-folding time is tau. The first short
  // batch (25 samples, t in (0, 0.05] s) already holds X_0 = A (1 - mean exp) ~ 0.077 A, so the mark
  // X_0 + (1 - 1/e)(A - X_0) is reached at t* = -tau ln((1 - 0.632)(1 - X_0 / A)) ~ 1.08 tau; the
  // answer is a short batch's mean time, so it lies within one batch (0.05 s) of t*, plus the
  // noise's shift (sd 0.1 A / 5 per batch mean: below 0.02 s at this slope).
  const auto t = times();
  for (double tau : {0.1, 0.3, 0.6}) {
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::vector<double> x;
    for (double ti : t) x.push_back(0.1 * (1 - std::exp(-ti / tau)) + noise(rng));
    double first = 0;
    for (int i = 0; i < 25; ++i) first += 1 - std::exp(-t[static_cast<std::size_t>(i)] / tau);
    first /= 25;
    const double expected = -tau * std::log(std::exp(-1.0) * (1 - first));
    const IndexHistory h = index_history(t, x, kWindow);
    EXPECT_NEAR(h.build_up_time, expected, 0.05 + 0.02) << "tau = " << tau;
    EXPECT_NEAR(h.window.mean, 0.1, 5 * h.window.stderr_) << "tau = " << tau;
  }
}

TEST(IndexHistory, FlatSeriesHasNoBuildUpAndNoGrowth) {
  // A level that is there from the first sample: the rise X_w - X_0 is noise, below 3 sd.
  const auto t = times();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.2, 0.01);
  std::vector<double> x;
  for (std::size_t i = 0; i < t.size(); ++i) x.push_back(noise(rng));
  const IndexHistory h = index_history(t, x, kWindow);
  EXPECT_TRUE(std::isnan(h.build_up_time));
  EXPECT_FALSE(grows(h.window_trend));
  EXPECT_FALSE(grows(h.start_trend));
}

TEST(IndexHistory, LinearGrowthGivesBothSlopes) {
  // X = 0.05 + 0.02 t [1/s] with a little noise: both slopes 0.02 /s, both "grow"; a window that
  // starts later does not change a straight line's slope. Tolerance: 4 standard errors.
  const auto t = times();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<double> x;
  for (double ti : t) x.push_back(0.05 + 0.02 * ti + noise(rng));
  const IndexHistory h = index_history(t, x, kWindow);
  EXPECT_NEAR(h.window_trend.slope, 0.02, 4 * h.window_trend.stderr_);
  EXPECT_NEAR(h.start_trend.slope, 0.02, 4 * h.start_trend.stderr_);
  EXPECT_LT(h.start_trend.stderr_, h.window_trend.stderr_);  // a longer lever arm
  EXPECT_TRUE(grows(h.window_trend));
  EXPECT_TRUE(grows(h.start_trend));
  // A falling series does not "grow".
  for (double& v : x) v = -v;
  EXPECT_FALSE(grows(index_history(t, x, kWindow).window_trend));
}

TEST(IndexHistory, FalseGrowthRateIsTheStudentTail) {
  // White noise: the slope over 10 batch means divided by its error is Student-t with 8 degrees
  // of freedom, so "grows" (> 3 standard errors) has the one-sided chance P(T_8 > 3) = 0.00854
  // (tables of Student's t; the figure docs/reproduction.md multiplies by the number of tests).
  // 8,000 series: expected 68 hits, binomial sd 8.2; accepted within 4 sd (a normal tail, 0.00135,
  // would give 11: 7 sd below).
  const auto t = times();
  std::mt19937 rng(2026);
  std::normal_distribution<double> noise(0.0, 1.0);
  constexpr int kSeries = 8000;
  int hits = 0;
  std::vector<double> x(t.size());
  for (int s = 0; s < kSeries; ++s) {
    for (double& v : x) v = noise(rng);
    hits += grows(index_history(t, x, kWindow).window_trend) ? 1 : 0;
  }
  const double expected = 0.00854 * kSeries, sd = std::sqrt(expected * (1 - 0.00854));
  EXPECT_NEAR(hits, expected, 4 * sd);
}

TEST(IndexHistory, NonFiniteValuesAreSkipped) {
  const auto t = times();
  std::vector<double> x(t.size(), 0.3);
  for (std::size_t i = 0; i < x.size(); i += 7) x[i] = std::nan("");
  const IndexHistory h = index_history(t, x, kWindow);
  EXPECT_NEAR(h.window.mean, 0.3, 1e-14);
  EXPECT_NEAR(h.window_trend.slope, 0.0, 1e-12);
  EXPECT_THROW(index_history(t, std::vector<double>(3, 0.0), kWindow), std::invalid_argument);
}

}  // namespace
}  // namespace pipeflow::analysis
