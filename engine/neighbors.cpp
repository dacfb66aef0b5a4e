#include "engine/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/parallel.hpp"

namespace pipeflow {

double SkinRule::next(double skin, std::int64_t steps) const {
  if (gain <= 0) return skin;
  // u = s / (2 n) [m/step]: the rate at which the last build used up its skin.
  const double u = skin / (2.0 * static_cast<double>(std::max<std::int64_t>(steps, 1)));
  const double target = std::clamp(gain * std::sqrt(u * d), min, max);
  // Held while the target stays within a factor kHold of it: near its optimum the cost is flat,
  // and every new skin may re-make the cell grid (grid_cells), which at a build every ~50 steps
  // (the auto step) cost as much as the skin saved.
  if (target * kHold >= skin && target <= skin * kHold) return skin;
  return target;
}

bool NeighborList::fits(const SkinRule& rule, double s) const {
  if (!(s > 0) || !std::isfinite(s) || s > bin_skin_) return false;
  return rule.gain <= 0 || (rule.min > 0 && rule.max <= bin_skin_ && s >= rule.min && s <= rule.max);
}

bool NeighborList::valid_skin(double s) const { return fits(s_.rule, s); }

void NeighborList::set_rule(const SkinRule& rule) {
  if (!fits(rule, s_.skin))
    throw std::invalid_argument("neighbour skin rule: the current skin " + std::to_string(s_.skin) +
                                " m lies outside its bounds, or they exceed the texture bins' skin");
  s_.rule = rule;
}

void NeighborList::set_skin(double s) {
  if (!valid_skin(s)) throw std::invalid_argument("neighbour skin " + std::to_string(s) + " m out of range");
  if (s == s_.skin) return;
  s_.skin = s;
  grid_cells();
}

void NeighborList::rebuild(Particles& p, std::size_t blocks, std::int64_t now) {
  set_skin(s_.rule.next(s_.skin, now - built_at));
  build(p, blocks);
  built_at = now;
}

void NeighborList::configure(const NeighborSettings& s, const std::vector<TextureSphere>& tex) {
  bin_skin_ = s.rule.gain > 0 ? s.rule.max : s.skin;
  if (!fits(s.rule, s.skin))
    throw std::invalid_argument("neighbour skin rule: the first skin must lie within its bounds");
  s_ = s;
  built_at = 0;
  stencil_start_.clear();
  grid_cells();

  // Texture spheres, sorted once into z bins at least one texture cut-off wide for the largest
  // skin (never re-binned: the lists and histories name texture spheres by their index here).
  double rg = 0;
  for (const auto& t : tex) rg = std::max(rg, t.radius);
  const double tcut = s.max_radius + rg + bin_skin_;
  tbins_ = static_cast<int>(std::floor(s.length / tcut));
  if (tbins_ < 3) tbins_ = 1;
  tbin_width_ = s.length / tbins_;
  std::vector<std::vector<TextureSphere>> bins(tbins_);
  for (const auto& t : tex) {
    int b = std::clamp(static_cast<int>(t.x.z() / tbin_width_), 0, tbins_ - 1);
    bins[b].push_back(t);
  }
  texture_.clear();
  tbin_start_.assign(tbins_ + 1, 0);
  for (int b = 0; b < tbins_; ++b) {
    tbin_start_[b] = static_cast<std::uint32_t>(texture_.size());
    texture_.insert(texture_.end(), bins[b].begin(), bins[b].end());
  }
  tbin_start_[tbins_] = static_cast<std::uint32_t>(texture_.size());
}

void NeighborList::grid_cells() {
  const double cut = 2 * s_.max_radius + s_.skin;  // largest pair cut-off [m]
  const int ncx = std::max(1, static_cast<int>(std::floor(2 * s_.pipe_radius / cut)));
  int ncz = static_cast<int>(std::floor(s_.length / cut));
  if (ncz < 3) ncz = 1;  // short pipe: one z cell, minimum image handles the period
  if (ncx == ncx_ && ncz == ncz_ && !stencil_start_.empty()) return;  // the grid still fits
  ncx_ = ncx;
  ncz_ = ncz;
  cell_x_ = 2 * s_.pipe_radius / ncx_;
  cell_z_ = s_.length / ncz_;

  // Each cell's neighbour cells (x, y bounded; z periodic), kept only when their index is >= the
  // cell's own: slots are sorted by cell, so lower cells hold only slots below any i of this cell
  // and cannot give a pair j > i. Sorted ascending and merged into runs of consecutive cells
  // (x-neighbours are consecutive), whose slots are then one contiguous range: the pairs come out
  // in slot order and the search loops over a few ranges instead of up to 27 mostly empty cells.
  const int zr = ncz_ >= 3 ? 1 : 0;
  stencil_start_.assign(1, 0);
  stencil_.clear();
  std::vector<std::uint32_t> cells;
  for (int cz = 0; cz < ncz_; ++cz)
    for (int cy = 0; cy < ncx_; ++cy)
      for (int cx = 0; cx < ncx_; ++cx) {
        const std::uint32_t c = static_cast<std::uint32_t>((cz * ncx_ + cy) * ncx_ + cx);
        cells.clear();
        for (int dz = -zr; dz <= zr; ++dz) {
          const int z2 = ((cz + dz) % ncz_ + ncz_) % ncz_;
          for (int y2 = std::max(0, cy - 1); y2 <= std::min(ncx_ - 1, cy + 1); ++y2)
            for (int x2 = std::max(0, cx - 1); x2 <= std::min(ncx_ - 1, cx + 1); ++x2) {
              const auto c2 = static_cast<std::uint32_t>((z2 * ncx_ + y2) * ncx_ + x2);
              if (c2 >= c) cells.push_back(c2);
            }
        }
        std::sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
        for (std::size_t k = 0; k < cells.size(); ++k) {
          if (k > 0 && cells[k] == stencil_.back() + 1) stencil_.back() = cells[k];  // extend the run
          else stencil_.insert(stencil_.end(), {cells[k], cells[k]});
        }
        stencil_start_.push_back(static_cast<std::uint32_t>(stencil_.size()));
      }
}

void NeighborList::collect_history(const Particles& p) {
  // Gather the active entries of the old list (in contact, or with a non-zero history), keyed
  // by permanent id.
  const std::size_t n = p.size();
  hist_start_.assign(n + 1, 0);
  thist_start_.assign(n + 1, 0);
  if (start.size() != n + 1) {
    hist_.clear();
    thist_.clear();
    return;
  }
  // Lists filled by hand (tests) may come without flags: then no entry counts as touching.
  if (touch.size() != partner.size()) touch.assign(partner.size(), 0);
  if (ttouch.size() != tpartner.size()) ttouch.assign(tpartner.size(), 0);
  auto active = [](std::uint8_t t, const Vec3& h) { return t != 0 || h.squaredNorm() > 0; };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k)
      if (active(touch[k], spring[k])) ++hist_start_[std::min(p.id[i], p.id[partner[k]]) + 1];
    for (std::uint32_t k = tstart[i]; k < tstart[i + 1]; ++k)
      if (active(ttouch[k], tspring[k])) ++thist_start_[p.id[i] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    hist_start_[i + 1] += hist_start_[i];
    thist_start_[i + 1] += thist_start_[i];
  }
  hist_.resize(hist_start_[n]);
  thist_.resize(thist_start_[n]);
  std::vector<std::uint32_t> fill(hist_start_.begin(), hist_start_.end() - 1);
  std::vector<std::uint32_t> tfill(thist_start_.begin(), thist_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      if (!active(touch[k], spring[k])) continue;
      const std::uint32_t a = p.id[i], b = p.id[partner[k]];
      if (a < b) hist_[fill[a]++] = {b, spring[k], touch[k]};
      else hist_[fill[b]++] = {a, -spring[k], touch[k]};
    }
    for (std::uint32_t k = tstart[i]; k < tstart[i + 1]; ++k)
      if (active(ttouch[k], tspring[k])) thist_[tfill[p.id[i]]++] = {tpartner[k], tspring[k], ttouch[k]};
  }
}

// The steps of build after collect_history, declared [[gnu::always_inline]] (neighbors.hpp).

namespace {
constexpr std::uint32_t kNotFinite = 0xffffffffu;  // cell_of_ of a grain with a non-finite position
}  // namespace

void NeighborList::cells_of(const Particles& p, std::size_t i0, std::size_t i1) {
  const double R = s_.pipe_radius;
  for (std::size_t i = i0; i < i1; ++i) {
    const Vec3 x = p.x[i];
    if (!x.allFinite()) {
      cell_of_[i] = kNotFinite;
      continue;
    }
    int cx = std::clamp(static_cast<int>((x.x() + R) / cell_x_), 0, ncx_ - 1);
    int cy = std::clamp(static_cast<int>((x.y() + R) / cell_x_), 0, ncx_ - 1);
    int cz = std::clamp(static_cast<int>(x.z() / cell_z_), 0, ncz_ - 1);
    cell_of_[i] = static_cast<std::uint32_t>((cz * ncx_ + cy) * ncx_ + cx);
  }
}

void NeighborList::sort_by_cell(Particles& p, std::size_t blocks) {
  // Counting sort of the particles by cell, then reorder all particle arrays.
  const std::size_t n = p.size();
  const int ncells = ncx_ * ncx_ * ncz_;
  cell_of_.resize(n);
  for_each_block(blocks, [&](std::size_t b) { cells_of(p, block_bound(n, blocks, b), block_bound(n, blocks, b + 1)); });
  count_.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (cell_of_[i] == kNotFinite)
      throw std::runtime_error("simulation unstable: grain " + std::to_string(p.id[i]) +
                               " has a non-finite position (time step too large for this stiffness?)");
    ++count_[cell_of_[i] + 1];
  }
  for (int c = 0; c < ncells; ++c) count_[c + 1] += count_[c];
  cell_start_ = count_;
  order_.resize(n);
  {
    std::vector<std::uint32_t> fill(count_.begin(), count_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }
  p.permute(order_, blocks);
}

std::size_t NeighborList::pairs_of_cells(const Particles& p, std::size_t c0, std::size_t c1,
                                         std::vector<std::uint32_t>& out) {
  // Pair list over each cell's stencil runs (configure), j > i by slot, in slot order. Every
  // candidate is written and the count advanced only when it is within the cut-off: no branch on
  // the distance test (about half the candidates pass, an unpredictable branch).
  const double L = s_.length, halfL = 0.5 * L;
  const double skin = s_.skin;
  const double* px = p.x.x();
  const double* py = p.x.y();
  const double* pz = p.x.z();
  const double* radius = p.radius.data();
  std::size_t count = 0;  // `out` keeps the last build's size as a start; it grows as needed
  for (std::size_t c = c0; c < c1; ++c) {
    const std::uint32_t* first = stencil_.data() + stencil_start_[c];
    const std::uint32_t* last = stencil_.data() + stencil_start_[c + 1];
    std::size_t candidates = 0;  // slots in the cell's runs: at most this many pairs per grain
    for (const std::uint32_t* run = first; run != last; run += 2)
      candidates += cell_start_[run[1] + 1] - cell_start_[run[0]];
    for (std::uint32_t i = cell_start_[c]; i < cell_start_[c + 1]; ++i) {
      start[i] = static_cast<std::uint32_t>(count);
      if (count + candidates > out.size()) out.resize(2 * (count + candidates));
      std::uint32_t* o = out.data();
      const double xi = px[i], yi = py[i], zi = pz[i], ri = radius[i] + skin;
      for (const std::uint32_t* run = first; run != last; run += 2) {
        // Slots of the cells run[0] .. run[1]; the own cell (first) from i + 1 on.
        const std::uint32_t end = cell_start_[run[1] + 1];
        for (std::uint32_t j = std::max(cell_start_[run[0]], i + 1); j < end; ++j) {
          const double dx = xi - px[j], dy = yi - py[j];
          double dz = zi - pz[j];
          if (dz > halfL) dz -= L;
          else if (dz < -halfL) dz += L;
          const double rc = ri + radius[j];
          o[count] = j;
          count += dx * dx + dy * dy + dz * dz < rc * rc;
        }
      }
    }
  }
  return count;
}

void NeighborList::join_blocks(std::size_t blocks, const std::vector<std::size_t>& grain_bound,
                               std::vector<std::vector<std::uint32_t>>& lists,
                               const std::vector<std::size_t>& sizes, std::vector<std::uint32_t>& first,
                               std::vector<std::uint32_t>& joined) {
  std::vector<std::size_t> offset(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) offset[b + 1] = offset[b] + sizes[b];
  joined.resize(offset[blocks]);
  for_each_block(blocks, [&](std::size_t b) {
    for (std::size_t i = grain_bound[b]; i < grain_bound[b + 1]; ++i)
      first[i] += static_cast<std::uint32_t>(offset[b]);
    std::copy_n(lists[b].begin(), sizes[b], joined.begin() + static_cast<std::ptrdiff_t>(offset[b]));
  });
}

void NeighborList::list_pairs(const Particles& p, std::size_t blocks) {
  const std::size_t n = p.size();
  const std::size_t ncells = static_cast<std::size_t>(ncx_) * ncx_ * ncz_;
  start.assign(n + 1, 0);
  if (blocks <= 1) {
    partner.resize(pairs_of_cells(p, 0, ncells, partner));
  } else {
    // Blocks of whole cells, about n / blocks grains each.
    std::vector<std::size_t> cell_bound(blocks + 1, ncells);
    block_grain_.assign(blocks + 1, n);
    for (std::size_t b = 0; b < blocks; ++b) {
      const auto t = static_cast<std::uint32_t>(block_bound(n, blocks, b));
      cell_bound[b] = static_cast<std::size_t>(
          std::lower_bound(cell_start_.begin(), cell_start_.begin() + static_cast<std::ptrdiff_t>(ncells), t) -
          cell_start_.begin());
      block_grain_[b] = cell_start_[cell_bound[b]];
    }
    block_list_.resize(blocks);
    block_size_.resize(blocks);
    for_each_block(blocks, [&](std::size_t b) {
      block_size_[b] = pairs_of_cells(p, cell_bound[b], cell_bound[b + 1], block_list_[b]);
    });
    join_blocks(blocks, block_grain_, block_list_, block_size_, start, partner);
  }
  start[n] = static_cast<std::uint32_t>(partner.size());
  spring.assign(partner.size(), Vec3::Zero());
  touch.assign(partner.size(), 0);
}

void NeighborList::texture_of(const Particles& p, std::size_t i0, std::size_t i1, std::vector<std::uint32_t>& out) {
  // Grain-texture list: only grains within reach of the wall look at the texture bins.
  const double R = s_.pipe_radius, L = s_.length, halfL = 0.5 * L;
  const int br = tbins_ >= 3 ? 1 : 0;
  out.clear();
  for (std::size_t i = i0; i < i1; ++i) {
    tstart[i] = static_cast<std::uint32_t>(out.size());
    if (texture_.empty()) continue;
    const Vec3 xi = p.x[i];
    // Distance from the axis; the 1e-12 m margin of the test below covers its rounding.
    const double rho = std::sqrt(xi.x() * xi.x() + xi.y() * xi.y());
    const double reach = p.radius[i] + s_.skin + texture_.front().radius;
    if (R - rho >= reach + 1e-12) continue;
    const int b = std::clamp(static_cast<int>(xi.z() / tbin_width_), 0, tbins_ - 1);
    for (int db = -br; db <= br; ++db) {
      const int b2 = ((b + db) % tbins_ + tbins_) % tbins_;
      for (std::uint32_t t = tbin_start_[b2]; t < tbin_start_[b2 + 1]; ++t) {
        Vec3 d = xi - texture_[t].x;
        if (d.z() > halfL) d.z() -= L;
        else if (d.z() < -halfL) d.z() += L;
        const double rc = p.radius[i] + texture_[t].radius + s_.skin;
        if (d.squaredNorm() < rc * rc) out.push_back(t);
      }
    }
    std::sort(out.begin() + tstart[i], out.end());
  }
}

void NeighborList::list_texture(const Particles& p, std::size_t blocks) {
  const std::size_t n = p.size();
  tstart.assign(n + 1, 0);
  if (blocks <= 1 || texture_.empty()) {
    texture_of(p, 0, n, tpartner);
  } else {
    block_grain_.resize(blocks + 1);
    for (std::size_t b = 0; b <= blocks; ++b) block_grain_[b] = block_bound(n, blocks, b);
    block_list_.resize(blocks);
    block_size_.resize(blocks);
    for_each_block(blocks, [&](std::size_t b) {
      texture_of(p, block_grain_[b], block_grain_[b + 1], block_list_[b]);
      block_size_[b] = block_list_[b].size();
    });
    join_blocks(blocks, block_grain_, block_list_, block_size_, tstart, tpartner);
  }
  tstart[n] = static_cast<std::uint32_t>(tpartner.size());
  tspring.assign(tpartner.size(), Vec3::Zero());
  ttouch.assign(tpartner.size(), 0);
}

void NeighborList::carry_of(const Particles& p, std::size_t i0, std::size_t i1) {
  // What collect_history gathered from the old list, onto the new entries of the same two
  // bodies (grains by permanent id): history and touch flag.
  if (!hist_.empty())
    for (std::size_t i = i0; i < i1; ++i)
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t a = p.id[i], b = p.id[partner[k]];
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        for (std::uint32_t h = hist_start_[lo]; h < hist_start_[lo + 1]; ++h)
          if (hist_[h].other == hi) {
            spring[k] = a == lo ? hist_[h].value : Vec3(-hist_[h].value);
            touch[k] = hist_[h].touch;
            break;
          }
      }
  if (!thist_.empty())
    for (std::size_t i = i0; i < i1; ++i)
      for (std::uint32_t k = tstart[i]; k < tstart[i + 1]; ++k) {
        const std::uint32_t a = p.id[i];
        for (std::uint32_t h = thist_start_[a]; h < thist_start_[a + 1]; ++h)
          if (thist_[h].other == tpartner[k]) {
            tspring[k] = thist_[h].value;
            ttouch[k] = thist_[h].touch;
            break;
          }
      }
}

void NeighborList::carry_history(const Particles& p, std::size_t blocks) {
  const std::size_t n = p.size();
  for_each_block(blocks, [&](std::size_t b) { carry_of(p, block_bound(n, blocks, b), block_bound(n, blocks, b + 1)); });
}

void NeighborList::build(Particles& p) { build(p, 1); }

void NeighborList::build(Particles& p, std::size_t blocks) {
  if (blocks < 1) blocks = 1;
  collect_history(p);
  sort_by_cell(p, blocks);
  list_pairs(p, blocks);
  list_texture(p, blocks);
  carry_history(p, blocks);
  x_at_build = p.x;
  ++builds;
}

}  // namespace pipeflow
