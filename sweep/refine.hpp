// The refinement rule of a self-refining phase diagram (docs/campaigns.md "Refinement"): given
// the cells of a two-axis grid and what the runs at their corners found, which cells to split
// and which new points that takes. Pure: no scene, no store, no simulation.
//
// Points live on an integer lattice so that midpoints are exact and repeatable: the base grid's
// value index i along an axis is lattice coordinate i * 2^depth (depth = the number of rounds),
// so that `depth` halvings of a base cell still land on integers. Lattice coordinates become axis
// values only in sweep/refine_runs.cpp (lattice_value).
#pragma once
#include <compare>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pipeflow::refine {

/// A point of one slice (`group`: the values of the campaign's other axes) of the lattice.
struct LatticePoint {
  int group = 0;
  std::int64_t u = 0, v = 0;
  auto operator<=>(const LatticePoint&) const = default;
};

/// A square cell [u0, u0 + size] x [v0, v0 + size] of one slice, in lattice units.
struct Cell {
  int group = 0;
  std::int64_t u0 = 0, v0 = 0, size = 1;
  auto operator<=>(const Cell&) const = default;
};

/// What the run at a point found: nothing (no run: excluded, failed for good, invalid scene, or
/// the result missing), a category (categorical `by`) or a number (numeric `by`).
struct Sample {
  bool present = false;
  std::string label;
  double number = 0;
};

struct RuleOptions {
  bool categorical = true;
  /// Numeric: a cell is split when (max - min of its corners) / range exceeds this.
  double threshold = 0.1;
  /// Numeric: the result's range over the campaign (max - min of every present sample); <= 0:
  /// nothing is split.
  double range = 0;
};

/// The loss of a cell from its corners' samples (corners without a sample are left out; fewer than
/// two present: 0). Categorical: 1 when the present corners do not all agree, else 0. Numeric: the
/// corners' spread scaled by options.range.
double cell_loss(const std::vector<Sample>& corners, const RuleOptions& options);

/// The corners of a cell, in the order (u0,v0), (u1,v0), (u0,v1), (u1,v1).
std::vector<LatticePoint> corners_of(const Cell& c);

/// What one round decides.
struct Round {
  std::vector<Cell> split;            ///< the cells split, in the order they were chosen
  std::vector<LatticePoint> points;   ///< new points (edge midpoints and centres), in that order
  std::vector<Cell> leaves;           ///< the leaf cells after the round (input leaves, split ones replaced)
};

/// One round of refinement. Candidates are the leaves of size >= 2 whose loss is above the
/// threshold (categorical: whose corners disagree), taken by loss, then larger cells first, then
/// by group, v0, u0 (so ties are broken the same way every time). Splitting a cell adds its centre
/// and its four edge midpoints, less the points already `known` or added earlier in the round,
/// until `budget` points are added: the cell that reaches the budget is split with the points that
/// fit (centre first), its other midpoints left without a sample. `sample(p)` is asked only for
/// known points.
Round next_round(const std::vector<Cell>& leaves, const std::vector<LatticePoint>& known,
                 const std::function<Sample(const LatticePoint&)>& sample, const RuleOptions& options,
                 std::size_t budget);

/// The base cells of one slice of an nx x ny grid at lattice depth `depth` (cells of size 2^depth).
std::vector<Cell> base_cells(int group, std::size_t nx, std::size_t ny, int depth);

}  // namespace pipeflow::refine
