// Flux statistics and the regime classifier on synthetic series with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/flux.hpp"
#include "analysis/regime.hpp"

namespace pipeflow::analysis {
namespace {

constexpr double kG = 9.81;

std::vector<double> times(int n, double dt) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(i * dt);
  return t;
}

TEST(LinearSlope, RecoversALine) {
  const auto t = times(50, 0.01);
  std::vector<double> y;
  for (double x : t) y.push_back(-2.5 * x + 0.7);
  EXPECT_NEAR(linear_slope(t, y), -2.5, 1e-12);
  EXPECT_EQ(linear_slope({1.0}, {2.0}), 0.0);
}

TEST(FluxStats, WindowMeanSlopeAndRelativeChange) {
  const auto t = times(1001, 0.001);  // 0 .. 1 s
  std::vector<double> q;
  for (double x : t) q.push_back(x < 0.5 ? 100.0 : 2.0 + 0.4 * (x - 0.5));  // transient ignored
  const FluxStats s = flux_stats(t, q, 0.5);
  EXPECT_EQ(s.samples, 501);
  EXPECT_NEAR(s.mean.mean, 2.1, 1e-3);
  EXPECT_NEAR(s.slope, 0.4, 1e-9);
  EXPECT_NEAR(s.window, 0.5, 1e-12);
  EXPECT_NEAR(s.relative_change, 0.4 * 0.5 / 2.1, 1e-3);
}

RegimeInput input_for(const std::vector<double>& t, const std::vector<double>& q, double mass) {
  RegimeInput in;
  in.flux = flux_stats(t, q, 0.2);
  in.mass = mass;
  in.length = 1;
  in.pipe_diameter = 0.012;
  in.gravity = kG;
  return in;
}

TEST(Regime, FreeFallSteadyJammedWaves) {
  const double M = 0.06;  // kg
  const auto t = times(1001, 0.001);
  std::vector<double> fall, steady, jam;
  for (double x : t) {
    fall.push_back(M * kG * x / 1.0);                        // q = M g t / L
    steady.push_back(0.05 * (1 + 0.02 * std::sin(60 * x)));  // flat with noise
    jam.push_back(1e-7 * std::sin(30 * x));
  }
  EXPECT_EQ(classify_regime(input_for(t, fall, M)), Regime::FreeFall);
  EXPECT_EQ(classify_regime(input_for(t, steady, M)), Regime::Steady);
  EXPECT_EQ(classify_regime(input_for(t, jam, M)), Regime::Jammed);
  // Slowly rising but far below free fall: still steady.
  std::vector<double> creep;
  for (double x : t) creep.push_back(0.05 + 0.1 * M * kG * x);
  EXPECT_EQ(classify_regime(input_for(t, creep, M)), Regime::Steady);
  // A coherent pattern with a variance well above Poisson noise: density waves.
  RegimeInput w = input_for(t, steady, M);
  w.wave.valid = true;
  w.wave.coherence = 0.8;
  w.wave.noise_ratio = 5;
  EXPECT_EQ(classify_regime(w), Regime::DensityWaves);
  w.wave.noise_ratio = 1.2;  // coherent but at the noise level: steady
  EXPECT_EQ(classify_regime(w), Regime::Steady);
  // A stop as jammed wins over everything.
  RegimeInput j = input_for(t, fall, M);
  j.stopped_jammed = true;
  EXPECT_EQ(classify_regime(j), Regime::Jammed);
}

TEST(Regime, NamesAndCodes) {
  EXPECT_STREQ(regime_name(Regime::DensityWaves), "density_waves");
  EXPECT_EQ(regime_from_code(0.0), Regime::Jammed);
  EXPECT_EQ(regime_from_code(3.0), Regime::FreeFall);
  EXPECT_FALSE(regime_from_code(NAN).has_value());
  EXPECT_FALSE(regime_from_code(4.0).has_value());
  EXPECT_FALSE(regime_from_code(1.5).has_value());
}

}  // namespace
}  // namespace pipeflow::analysis
