// The refinement rule (sweep/refine.hpp) on synthetic results with a known boundary: the points
// land next to it, rounds and the run budget bound the work, and a repeat gives the same points.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "sweep/refine.hpp"

using namespace pipeflow::refine;

namespace {

/// A synthetic field on the unit square: its value at (x, y).
using Field = std::function<Sample(double x, double y)>;

struct Outcome {
  std::vector<std::vector<LatticePoint>> rounds;  ///< the points of each round
  std::vector<Cell> leaves;
  std::int64_t scale = 1;  ///< lattice steps per base cell
  std::size_t n = 0;       ///< base values per axis
};

double coord(const Outcome& o, std::int64_t u) {
  return static_cast<double>(u) / static_cast<double>(o.scale * static_cast<std::int64_t>(o.n - 1));
}

/// The base grid of n x n points on [0, 1]^2, then `rounds` rounds of the rule with `max_runs`
/// refined points in all, each round seeing only the samples of the points before it.
Outcome refine_field(const Field& f, std::size_t n, int rounds, std::size_t max_runs, RuleOptions options = {}) {
  Outcome o;
  o.n = n;
  o.scale = std::int64_t{1} << rounds;
  std::vector<LatticePoint> known;
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i)
      known.push_back({0, static_cast<std::int64_t>(i) * o.scale, static_cast<std::int64_t>(j) * o.scale});
  o.leaves = base_cells(0, n, n, rounds);
  std::size_t used = 0;
  for (int k = 1; k <= rounds; ++k) {
    auto sample = [&](const LatticePoint& p) { return f(coord(o, p.u), coord(o, p.v)); };
    const Round r = next_round(o.leaves, known, sample, options, max_runs - used);
    used += r.points.size();
    known.insert(known.end(), r.points.begin(), r.points.end());
    o.leaves = r.leaves;
    o.rounds.push_back(r.points);
  }
  return o;
}

Sample label(bool inside) { return {true, inside ? "in" : "out", 0}; }

// The boundary x + 0.5 y = 0.6 (a step along a line) and its distance function.
Sample step(double x, double y) { return label(x + 0.5 * y > 0.6); }
double step_distance(double x, double y) { return std::fabs(x + 0.5 * y - 0.6) / std::sqrt(1.25); }
// The circle of radius 0.35 about (0.5, 0.5).
Sample disc(double x, double y) { return label(std::hypot(x - 0.5, y - 0.5) < 0.35); }
double disc_distance(double x, double y) { return std::fabs(std::hypot(x - 0.5, y - 0.5) - 0.35); }

/// Every point of round k lies in a cell of round k's size (base size / 2^(k-1)) that the
/// boundary crosses, so it is at most that cell's diagonal from the boundary.
void expect_near(const Outcome& o, const std::function<double(double, double)>& distance) {
  const double base = 1.0 / static_cast<double>(o.n - 1);
  for (std::size_t k = 0; k < o.rounds.size(); ++k) {
    const double diagonal = std::sqrt(2.0) * base / std::pow(2.0, static_cast<double>(k));
    for (const auto& p : o.rounds[k])
      EXPECT_LE(distance(coord(o, p.u), coord(o, p.v)), diagonal + 1e-12)
          << "round " << k + 1 << " point (" << coord(o, p.u) << ", " << coord(o, p.v) << ")";
  }
}

std::size_t total(const Outcome& o) {
  std::size_t n = 0;
  for (const auto& r : o.rounds) n += r.size();
  return n;
}

}  // namespace

TEST(Refine, LossOfCorners) {
  RuleOptions cat;
  EXPECT_EQ(cell_loss({label(true), label(true), label(true), label(true)}, cat), 0);
  EXPECT_EQ(cell_loss({label(true), label(false), label(true), label(true)}, cat), 1);
  // Absent corners are left out; one present corner cannot disagree with anything.
  EXPECT_EQ(cell_loss({label(true), Sample{}, Sample{}, label(true)}, cat), 0);
  EXPECT_EQ(cell_loss({label(true), Sample{}, Sample{}, Sample{}}, cat), 0);
  RuleOptions num{false, 0.1, 4.0};
  EXPECT_DOUBLE_EQ(cell_loss({{true, "", 1}, {true, "", 3}, {true, "", 2}, Sample{}}, num), 0.5);
  num.range = 0;  // a constant result: nothing to locate
  EXPECT_EQ(cell_loss({{true, "", 1}, {true, "", 3}}, num), 0);
}

TEST(Refine, StepAlongALineGetsPointsNearIt) {
  const Outcome o = refine_field(step, 5, 3, 1000);
  ASSERT_EQ(o.rounds.size(), 3u);
  for (const auto& r : o.rounds) EXPECT_FALSE(r.empty());
  expect_near(o, step_distance);
  // Far fewer points than the uniform grid of the finest spacing (33 x 33 - 25 = 1064).
  EXPECT_LT(total(o), 300u);
}

TEST(Refine, CircleGetsPointsNearIt) {
  const Outcome o = refine_field(disc, 6, 3, 1000);
  for (const auto& r : o.rounds) EXPECT_FALSE(r.empty());
  expect_near(o, disc_distance);
  // The circle is found all round: points on each side of its centre.
  int left = 0, right = 0, below = 0, above = 0;
  for (const auto& p : o.rounds.back()) {
    const double x = coord(o, p.u), y = coord(o, p.v);
    left += x < 0.3, right += x > 0.7, below += y < 0.3, above += y > 0.7;
  }
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  EXPECT_GT(below, 0);
  EXPECT_GT(above, 0);
}

TEST(Refine, RoundsBoundTheDepth) {
  for (int rounds : {1, 2, 4}) {
    const Outcome o = refine_field(disc, 5, rounds, 100000);
    EXPECT_EQ(o.rounds.size(), static_cast<std::size_t>(rounds));
    std::int64_t smallest = o.scale;
    for (const auto& c : o.leaves) smallest = std::min(smallest, c.size);
    EXPECT_EQ(smallest, 1) << rounds << " rounds";  // halved exactly `rounds` times, never more
    for (const auto& r : o.rounds)
      for (const auto& p : r) {  // every point on the lattice of its depth, inside the grid
        EXPECT_GE(p.u, 0);
        EXPECT_LE(p.u, 4 * o.scale);
      }
  }
}

TEST(Refine, MaxRunsBoundsEveryRoundTogether) {
  for (std::size_t max_runs : {1u, 4u, 7u, 23u}) {
    const Outcome o = refine_field(disc, 6, 3, max_runs);
    EXPECT_EQ(total(o), max_runs) << "the circle needs more points than any of these budgets";
  }
  // With a budget of one cell, the first cell split is a base cell the circle crosses, and the
  // budget is spent in round 1.
  const Outcome o = refine_field(disc, 6, 3, 5);
  ASSERT_EQ(o.rounds[0].size(), 5u);
  EXPECT_TRUE(o.rounds[1].empty() && o.rounds[2].empty());
  expect_near(o, disc_distance);
}

TEST(Refine, RepeatGivesTheSamePoints) {
  const Outcome a = refine_field(disc, 6, 3, 40), b = refine_field(disc, 6, 3, 40);
  EXPECT_EQ(a.rounds, b.rounds);
  EXPECT_EQ(a.leaves, b.leaves);
}

TEST(Refine, NoBoundaryNoPoints) {
  const Outcome o = refine_field([](double, double) { return label(true); }, 5, 3, 1000);
  EXPECT_EQ(total(o), 0u);
}

TEST(Refine, NumericRefinesWhereTheResultChangesFast) {
  // A smooth ramp with a steep front at x = 0.5: cells across the front change by far more than
  // 10 % of the range, cells away from it by far less.
  auto ramp = [](double x, double) { return Sample{true, "", std::tanh((x - 0.5) * 40)}; };
  RuleOptions options{false, 0.1, 2.0};
  const Outcome o = refine_field(ramp, 5, 3, 1000, options);
  ASSERT_FALSE(o.rounds[0].empty());
  for (const auto& r : o.rounds)
    for (const auto& p : r) EXPECT_LE(std::fabs(coord(o, p.u) - 0.5), 0.25 + 1e-12);
}

TEST(Refine, CellsWithMissingCornersUseThePresentOnes) {
  // An excluded corner (no sample) does not stop a cell whose other corners disagree, and does
  // not split one whose other corners agree.
  auto f = [](double x, double y) { return (x == 0 && y == 0) ? Sample{} : label(x > 0.5); };
  const Outcome o = refine_field(f, 3, 1, 1000);
  // Base 3 x 3 on [0,1]: cells [0,0.5] agree on x <= 0.5 (false) except x = 0.5 itself is false
  // too; the cells [0.5, 1] have corners x = 0.5 (out) and x = 1 (in): split.
  for (const auto& p : o.rounds[0]) EXPECT_GE(coord(o, p.u), 0.5);
  EXPECT_FALSE(o.rounds[0].empty());
}
