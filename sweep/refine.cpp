#include "sweep/refine.hpp"

#include <algorithm>
#include <set>

namespace pipeflow::refine {

double cell_loss(const std::vector<Sample>& corners, const RuleOptions& options) {
  std::vector<const Sample*> present;
  for (const auto& s : corners)
    if (s.present) present.push_back(&s);
  if (present.size() < 2) return 0;
  if (options.categorical) {
    for (const Sample* s : present)
      if (s->label != present.front()->label) return 1;
    return 0;
  }
  if (!(options.range > 0)) return 0;
  double lo = present.front()->number, hi = lo;
  for (const Sample* s : present) {
    lo = std::min(lo, s->number);
    hi = std::max(hi, s->number);
  }
  return (hi - lo) / options.range;
}

std::vector<LatticePoint> corners_of(const Cell& c) {
  const std::int64_t u1 = c.u0 + c.size, v1 = c.v0 + c.size;
  return {{c.group, c.u0, c.v0}, {c.group, u1, c.v0}, {c.group, c.u0, v1}, {c.group, u1, v1}};
}

namespace {

/// The centre first (it decides the cell best), then the edge midpoints.
std::vector<LatticePoint> split_points(const Cell& c) {
  const std::int64_t h = c.size / 2, u1 = c.u0 + c.size, v1 = c.v0 + c.size;
  return {{c.group, c.u0 + h, c.v0 + h},
          {c.group, c.u0 + h, c.v0},
          {c.group, c.u0, c.v0 + h},
          {c.group, u1, c.v0 + h},
          {c.group, c.u0 + h, v1}};
}

std::vector<Cell> children(const Cell& c) {
  const std::int64_t h = c.size / 2;
  return {{c.group, c.u0, c.v0, h}, {c.group, c.u0 + h, c.v0, h}, {c.group, c.u0, c.v0 + h, h},
          {c.group, c.u0 + h, c.v0 + h, h}};
}

struct Candidate {
  double loss;
  Cell cell;
};

}  // namespace

Round next_round(const std::vector<Cell>& leaves, const std::vector<LatticePoint>& known,
                 const std::function<Sample(const LatticePoint&)>& sample, const RuleOptions& options,
                 std::size_t budget) {
  const std::set<LatticePoint> known_set(known.begin(), known.end());
  auto sample_at = [&](const LatticePoint& p) { return known_set.count(p) ? sample(p) : Sample{}; };

  std::vector<Candidate> candidates;
  for (const Cell& c : leaves) {
    if (c.size < 2) continue;
    std::vector<Sample> corners;
    for (const auto& p : corners_of(c)) corners.push_back(sample_at(p));
    const double loss = cell_loss(corners, options);
    const bool wanted = options.categorical ? loss > 0 : loss > options.threshold;
    if (wanted) candidates.push_back({loss, c});
  }
  // Largest loss first; then coarser cells (a boundary not yet located anywhere beats one already
  // located finely); then a fixed order of place, so that equal cells are taken the same way.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.loss != b.loss) return a.loss > b.loss;
    if (a.cell.size != b.cell.size) return a.cell.size > b.cell.size;
    if (a.cell.group != b.cell.group) return a.cell.group < b.cell.group;
    if (a.cell.v0 != b.cell.v0) return a.cell.v0 < b.cell.v0;
    return a.cell.u0 < b.cell.u0;
  });

  Round round;
  std::set<LatticePoint> added;
  std::set<Cell> split;
  std::size_t left = budget;
  for (const auto& cand : candidates) {
    std::vector<LatticePoint> fresh;
    for (const auto& p : split_points(cand.cell))
      if (!known_set.count(p) && !added.count(p)) fresh.push_back(p);
    // The last cell the budget reaches is split with what is left (centre first): its missing
    // midpoints stay without a sample, like excluded points, and every refined run is spent.
    if (fresh.size() > left) fresh.resize(left);
    if (fresh.empty() && left == 0) break;
    left -= fresh.size();
    for (const auto& p : fresh) {
      added.insert(p);
      round.points.push_back(p);
    }
    round.split.push_back(cand.cell);
    split.insert(cand.cell);
  }
  for (const Cell& c : leaves) {
    if (!split.count(c)) {
      round.leaves.push_back(c);
      continue;
    }
    for (const Cell& child : children(c)) round.leaves.push_back(child);
  }
  return round;
}

std::vector<Cell> base_cells(int group, std::size_t nx, std::size_t ny, int depth) {
  const std::int64_t s = std::int64_t{1} << depth;
  std::vector<Cell> cells;
  for (std::size_t j = 0; j + 1 < ny; ++j)
    for (std::size_t i = 0; i + 1 < nx; ++i)
      cells.push_back({group, static_cast<std::int64_t>(i) * s, static_cast<std::int64_t>(j) * s, s});
  return cells;
}

}  // namespace pipeflow::refine
