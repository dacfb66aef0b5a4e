// VFD and Lacey's index for perfectly mixed, perfectly separated and randomly mixed species.
#include <gtest/gtest.h>

#include <random>

#include "analysis/segregation.hpp"

namespace pipeflow::analysis {
namespace {

TEST(Segregation, PerfectMixingGivesZeroVfdAndLaceyNearOne) {
  // Both species spread alike over 10 cells (species b has twice the grains).
  std::vector<double> a, b;
  for (int k = 0; k < 10; ++k) a.push_back(5 + k), b.push_back(2 * (5 + k));
  const Segregation s = segregation_of_counts(a, b);
  EXPECT_NEAR(s.vfd, 0.0, 1e-12);
  // Every cell at the mean composition: s^2 = 0, M = s0^2/(s0^2 - sr^2) = 1/(1 - 1/<n>), <n> = 28.5.
  EXPECT_NEAR(s.lacey, 1 / (1 - 1 / 28.5), 1e-9);
}

TEST(Segregation, FullSeparationGivesVfdOneAndLaceyZero) {
  std::vector<double> a(10, 0.0), b(10, 0.0);
  for (int k = 0; k < 5; ++k) a[k] = 8;
  for (int k = 5; k < 10; ++k) b[k] = 3;
  const Segregation s = segregation_of_counts(a, b);
  EXPECT_NEAR(s.vfd, 1.0, 1e-12);
  EXPECT_NEAR(s.lacey, 0.0, 1e-12);
}

TEST(Segregation, HalfOverlapGivesHalf) {
  // a over cells 0-3, b over cells 2-5, uniform: shares 1/4 each, overlap in 2 of 4 cells.
  std::vector<double> a = {1, 1, 1, 1, 0, 0}, b = {0, 0, 1, 1, 1, 1};
  EXPECT_NEAR(segregation_of_counts(a, b).vfd, 0.5, 1e-12);
}

TEST(Segregation, RandomMixtureSitsAtItsNoiseFloor) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cell(0, 19);
  double vfd = 0, floor = 0, lacey = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> a(20, 0.0), b(20, 0.0);
    for (int i = 0; i < 300; ++i) a[static_cast<std::size_t>(cell(rng))] += 1;
    for (int i = 0; i < 600; ++i) b[static_cast<std::size_t>(cell(rng))] += 1;
    const Segregation s = segregation_of_counts(a, b);
    vfd += s.vfd / trials;
    floor += s.vfd_random / trials;
    lacey += s.lacey / trials;
  }
  EXPECT_NEAR(vfd, floor, 0.1 * floor);  // the floor estimate is good to 10 %
  EXPECT_NEAR(lacey, 1.0, 0.05);
}

TEST(Segregation, SeriesMergesBinsIntoCellsAndAveragesTheWindow) {
  // Two maps of 40 bins of 1 cm (L = 0.4 m); cells of 0.1 m -> 4 cells of 10 bins.
  DensityMap a, b;
  a.rows = b.rows = 4;
  a.cols = b.cols = 40;
  a.dt = b.dt = 0.1;
  a.dz = b.dz = 0.01;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 40; ++c) {
      const bool separated = r >= 2;  // mixed for t < 0.2, separated from t = 0.2 on
      a.data.push_back((separated ? (c < 20 ? 2.0 : 0.0) : 1.0) / 0.01);
      b.data.push_back((separated ? (c < 20 ? 0.0 : 2.0) : 1.0) / 0.01);
    }
  const SegregationSeries s = segregation_series(a, b, 0.1, 0.2);
  EXPECT_EQ(s.cells, 4);
  EXPECT_NEAR(s.cell_width, 0.1, 1e-12);
  ASSERT_EQ(s.vfd.size(), 4u);
  EXPECT_NEAR(s.vfd[0], 0.0, 1e-12);
  EXPECT_NEAR(s.vfd[3], 1.0, 1e-12);
  EXPECT_NEAR(s.vfd_mean, 1.0, 1e-12);  // window t >= 0.2: rows 2 and 3
  EXPECT_NEAR(s.lacey_mean, 0.0, 1e-12);
}

}  // namespace
}  // namespace pipeflow::analysis
