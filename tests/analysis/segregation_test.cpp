// VFD and Lacey's index for perfectly mixed, perfectly separated and randomly mixed species.
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(Segregation, LaceyVarianceFloorIsExactForRandomLabels) {
  // Fixed cell totals (uneven, some cells empty), labels dealt at random without replacement
  // (a shuffled deck of 300 a and 600 b): E[s^2] = P (1 - P) (C - 1) / (N - 1) exactly (header).
  // 4000 deals: s^2 / E[s^2] has relative sd ~ sqrt(2 / (C - 1)) = 0.35, the mean's standard
  // error 0.56 %; tolerance 2 %.
  std::vector<int> totals;
  for (int k = 0; k < 20; ++k) totals.push_back(k % 5 == 0 ? 0 : 20 + 7 * (k % 7));
  int n = 0;
  for (int c : totals) n += c;
  std::mt19937 rng(17);
  double s2 = 0, floor = 0;
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    std::vector<int> deck(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n / 3; ++i) deck[static_cast<std::size_t>(i)] = 1;
    std::shuffle(deck.begin(), deck.end(), rng);
    std::vector<double> a(totals.size(), 0.0), b(totals.size(), 0.0);
    std::size_t next = 0;
    for (std::size_t k = 0; k < totals.size(); ++k)
      for (int i = 0; i < totals[k]; ++i) (deck[next++] ? a : b)[k] += 1;
    const Segregation s = segregation_of_counts(a, b);
    s2 += s.lacey_variance / trials;
    floor += s.lacey_variance_random / trials;
  }
  const double P = static_cast<double>(n / 3) / n;
  EXPECT_NEAR(floor, P * (1 - P) * (16 - 1) / (n - 1), 1e-15);  // 16 non-empty cells, every deal
  EXPECT_NEAR(s2, floor, 0.02 * floor);
}

TEST(Segregation, SizeExtremesPickTheSmallestAndTheLargest) {
  auto pick = [](std::vector<double> d) {
    const SpeciesPair p = size_extremes(d, static_cast<int>(d.size()));
    return std::make_pair(p.small, p.large);
  };
  EXPECT_EQ(pick({0.0024, 0.0018}), std::make_pair(1, 0));
  EXPECT_EQ(pick({0.0018, 0.0024}), std::make_pair(0, 1));
  EXPECT_EQ(pick({0.0024, 0.0012, 0.0018}), std::make_pair(1, 0));
  EXPECT_EQ(pick({0.001, 0.001, 0.002}), std::make_pair(0, 2));  // first of the smallest
  EXPECT_EQ(pick({0.001, 0.002, 0.002}), std::make_pair(0, 2));  // last of the largest
  EXPECT_EQ(pick({0.002, 0.002, 0.002}), std::make_pair(0, 2));  // all equal: 0 and k - 1
  EXPECT_FALSE(size_extremes({0.002}, 1).valid);
  const SpeciesPair unknown = size_extremes({}, 3);  // no sizes given: 0 and k - 1
  EXPECT_TRUE(unknown.valid);
  EXPECT_EQ(unknown.small, 0);
  EXPECT_EQ(unknown.large, 2);
}

}  // namespace
}  // namespace pipeflow::analysis
