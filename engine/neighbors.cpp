#include "engine/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pipeflow {

void NeighborList::configure(const NeighborSettings& s, const std::vector<TextureSphere>& tex) {
  s_ = s;
  const double cut = 2 * s.max_radius + s.skin;  // largest pair cut-off [m]
  ncx_ = std::max(1, static_cast<int>(std::floor(2 * s.pipe_radius / cut)));
  cell_x_ = 2 * s.pipe_radius / ncx_;
  ncz_ = static_cast<int>(std::floor(s.length / cut));
  if (ncz_ < 3) ncz_ = 1;  // short pipe: one z cell, minimum image handles the period
  cell_z_ = s.length / ncz_;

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

  // Texture spheres, sorted once into z bins at least one texture cut-off wide.
  double rg = 0;
  for (const auto& t : tex) rg = std::max(rg, t.radius);
  const double tcut = s.max_radius + rg + s.skin;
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

void NeighborList::sort_by_cell(Particles& p) {
  // Counting sort of the particles by cell, then reorder all particle arrays.
  const std::size_t n = p.size();
  const double R = s_.pipe_radius;
  const int ncells = ncx_ * ncx_ * ncz_;
  cell_of_.resize(n);
  count_.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = p.x[i];
    if (!x.allFinite())
      throw std::runtime_error("simulation unstable: grain " + std::to_string(p.id[i]) +
                               " has a non-finite position (time step too large for this stiffness?)");
    int cx = std::clamp(static_cast<int>((x.x() + R) / cell_x_), 0, ncx_ - 1);
    int cy = std::clamp(static_cast<int>((x.y() + R) / cell_x_), 0, ncx_ - 1);
    int cz = std::clamp(static_cast<int>(x.z() / cell_z_), 0, ncz_ - 1);
    cell_of_[i] = static_cast<std::uint32_t>((cz * ncx_ + cy) * ncx_ + cx);
    ++count_[cell_of_[i] + 1];
  }
  for (int c = 0; c < ncells; ++c) count_[c + 1] += count_[c];
  cell_start_ = count_;
  order_.resize(n);
  {
    std::vector<std::uint32_t> fill(count_.begin(), count_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }
  p.permute(order_);
}

void NeighborList::list_pairs(const Particles& p) {
  // Pair list over each cell's stencil runs (configure), j > i by slot, in slot order. Every
  // candidate is written and the count advanced only when it is within the cut-off: no branch on
  // the distance test (about half the candidates pass, an unpredictable branch).
  const std::size_t n = p.size();
  const double L = s_.length, halfL = 0.5 * L;
  const int ncells = ncx_ * ncx_ * ncz_;
  start.assign(n + 1, 0);
  spring.clear();
  const double skin = s_.skin;
  const double* px = p.x.x();
  const double* py = p.x.y();
  const double* pz = p.x.z();
  const double* radius = p.radius.data();
  std::size_t count = 0;  // partner keeps last build's size as a start; it grows as needed
  for (int c = 0; c < ncells; ++c) {
    const std::uint32_t* first = stencil_.data() + stencil_start_[c];
    const std::uint32_t* last = stencil_.data() + stencil_start_[c + 1];
    std::size_t candidates = 0;  // slots in the cell's runs: at most this many pairs per grain
    for (const std::uint32_t* run = first; run != last; run += 2)
      candidates += cell_start_[run[1] + 1] - cell_start_[run[0]];
    for (std::uint32_t i = cell_start_[c]; i < cell_start_[c + 1]; ++i) {
      start[i] = static_cast<std::uint32_t>(count);
      if (count + candidates > partner.size()) partner.resize(2 * (count + candidates));
      std::uint32_t* out = partner.data();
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
          out[count] = j;
          count += dx * dx + dy * dy + dz * dz < rc * rc;
        }
      }
    }
  }
  partner.resize(count);
  start[n] = static_cast<std::uint32_t>(partner.size());
  spring.assign(partner.size(), Vec3::Zero());
  touch.assign(partner.size(), 0);
}

void NeighborList::list_texture(const Particles& p) {
  // Grain-texture list: only grains within reach of the wall look at the texture bins.
  const std::size_t n = p.size();
  const double R = s_.pipe_radius, L = s_.length, halfL = 0.5 * L;
  tstart.assign(n + 1, 0);
  tpartner.clear();
  const int br = tbins_ >= 3 ? 1 : 0;
  for (std::size_t i = 0; i < n; ++i) {
    tstart[i] = static_cast<std::uint32_t>(tpartner.size());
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
        if (d.squaredNorm() < rc * rc) tpartner.push_back(t);
      }
    }
    std::sort(tpartner.begin() + tstart[i], tpartner.end());
  }
  tstart[n] = static_cast<std::uint32_t>(tpartner.size());
  tspring.assign(tpartner.size(), Vec3::Zero());
  ttouch.assign(tpartner.size(), 0);
}

void NeighborList::carry_history(const Particles& p) {
  // What collect_history gathered from the old list, onto the new entries of the same two
  // bodies (grains by permanent id): history and touch flag.
  const std::size_t n = p.size();
  if (!hist_.empty())
    for (std::size_t i = 0; i < n; ++i)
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
    for (std::size_t i = 0; i < n; ++i)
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

void NeighborList::build(Particles& p) {
  collect_history(p);
  sort_by_cell(p);
  list_pairs(p);
  list_texture(p);
  carry_history(p);
  x_at_build = p.x;
  ++builds;
}

}  // namespace pipeflow
