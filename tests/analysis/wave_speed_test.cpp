// Wave speed from synthetic space-time maps: travelling patterns of known speed and pure noise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/wave_speed.hpp"

namespace pipeflow::analysis {
namespace {

/// n(z, t) = n0 (1 + a sum_k cos(2 pi k (z - c_z t) / L + p_k)) on a 1 m pipe with 417 bins.
DensityMap travelling(double c_z, int rows = 600, double dt = 1e-3, double noise = 0) {
  DensityMap m;
  m.rows = rows;
  m.cols = 417;
  m.dt = dt;
  m.dz = 1.0 / m.cols;
  m.z0 = 0.5 * m.dz;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0, 1);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const double z = m.z0 + c * m.dz, t = r * dt;
      double v = 1;
      for (int k : {1, 3, 7}) v += 0.2 * std::cos(2 * std::numbers::pi * k * (z - c_z * t) + k);
      m.data.push_back(400 * v + noise * gauss(rng));
    }
  return m;
}

TEST(WaveSpeed, DownwardWaveIsPositive) {
  // Lab frame -0.37 m/s along z = 0.37 m/s with the (downward) flow: 0.15 bins per row.
  const WaveSpeed w = wave_speed(travelling(-0.37));
  ASSERT_TRUE(w.valid);
  EXPECT_NEAR(w.speed_z, -0.37, 0.01 * 0.37);  // within 1 %
  EXPECT_NEAR(w.speed, 0.37, 0.01 * 0.37);
  EXPECT_GT(w.coherence, 0.95);
  EXPECT_GT(w.lag_rows, 1);  // refined to a longer lag for sub-bin accuracy
}

TEST(WaveSpeed, UpwardWaveIsNegativeAndFastWavesWork) {
  const WaveSpeed up = wave_speed(travelling(0.2));
  ASSERT_TRUE(up.valid);
  EXPECT_NEAR(up.speed, -0.2, 0.01 * 0.2);
  const WaveSpeed fast = wave_speed(travelling(-12.0));  // 5 bins per row
  EXPECT_NEAR(fast.speed, 12.0, 0.01 * 12.0);
}

TEST(WaveSpeed, RecoveredThroughNoise) {
  const WaveSpeed w = wave_speed(travelling(-1.1, 600, 1e-3, 60));
  EXPECT_NEAR(w.speed, 1.1, 0.02 * 1.1);  // within 2 % under 60/80 noise-to-signal per bin
  EXPECT_GT(w.coherence, 0.5);
}

TEST(WaveSpeed, NoiseOnlyIsIncoherentAndAtPoissonLevel) {
  DensityMap m = travelling(0, 400);
  std::mt19937 rng(3);
  for (auto& v : m.data) {
    // Poisson counts of mean 1 grain per bin, as line density.
    std::poisson_distribution<int> p(1.0);
    v = p(rng) / m.dz;
  }
  const WaveSpeed w = wave_speed(m);
  EXPECT_LT(std::fabs(w.coherence), 0.2);
  EXPECT_NEAR(w.noise_ratio, 1.0, 0.1);
}

TEST(WaveSpeed, TooFewRowsIsInvalid) {
  EXPECT_FALSE(wave_speed(travelling(-1, 1)).valid);
  EXPECT_FALSE(wave_speed(DensityMap{}).valid);
}

}  // namespace
}  // namespace pipeflow::analysis
