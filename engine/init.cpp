#include "engine/init.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/rng.hpp"

namespace pipeflow {

namespace {

/// Grains binned into the cells of a grid over the pipe's bounding box (z periodic; one z cell
/// when fewer than 3 fit), in CSR form: the grains of cell c are items[start[c] .. start[c+1]).
struct CellBins {
  int ncx = 1, ncz = 1;
  std::vector<std::uint32_t> start, items, cellof;
};

CellBins bin_grains(const Particles& p, double R, double L, double cell) {
  const std::size_t n = p.size();
  CellBins g;
  g.ncx = std::max(1, static_cast<int>(2 * R / cell));
  g.ncz = static_cast<int>(L / cell);
  if (g.ncz < 3) g.ncz = 1;
  const int ncx = g.ncx, ncz = g.ncz;
  const double cx_w = 2 * R / ncx, cz_w = L / ncz;
  g.start.assign(static_cast<std::size_t>(ncx * ncx * ncz) + 1, 0);
  g.items.resize(n);
  g.cellof.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.x[i];
    int a = std::clamp(static_cast<int>((x.x() + R) / cx_w), 0, ncx - 1);
    int b = std::clamp(static_cast<int>((x.y() + R) / cx_w), 0, ncx - 1);
    int c = std::clamp(static_cast<int>(x.z() / cz_w), 0, ncz - 1);
    g.cellof[i] = static_cast<std::uint32_t>((c * ncx + b) * ncx + a);
    ++g.start[g.cellof[i] + 1];
  }
  for (std::size_t c = 1; c < g.start.size(); ++c) g.start[c] += g.start[c - 1];
  std::vector<std::uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) g.items[fill[g.cellof[i]]++] = static_cast<std::uint32_t>(i);
  return g;
}

constexpr double kOvershoot = 1.05;  // moves overshoot so that shared neighbours do not re-create the overlap

/// Grain pairs of the sweep (Gauss-Seidel: each move is seen by the pairs after it): returns the
/// largest overlap ratio seen, before the moves; moves the pair apart only when move is set.
double relax_pairs(Particles& p, const CellBins& g, double L, Rng& rng, double inflate, bool move) {
  const std::size_t n = p.size();
  const double halfL = 0.5 * L;
  const int ncx = g.ncx, ncz = g.ncz;
  double worst = 0;
  const int zr = ncz >= 3 ? 1 : 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(g.cellof[i]);
    const int a = c % ncx, b = (c / ncx) % ncx, cz = c / (ncx * ncx);
    for (int dz = -zr; dz <= zr; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int a2 = a + dx, b2 = b + dy;
          if (a2 < 0 || b2 < 0 || a2 >= ncx || b2 >= ncx) continue;
          const int c2 = ((((cz + dz) % ncz + ncz) % ncz) * ncx + b2) * ncx + a2;
          for (std::uint32_t k = g.start[c2]; k < g.start[c2 + 1]; ++k) {
            const std::uint32_t j = g.items[k];
            if (j <= i) continue;
            Vec3 d = p.x[i] - p.x[j];
            if (d.z() > halfL) d.z() -= L;
            else if (d.z() < -halfL) d.z() += L;
            const double rs = inflate * (p.radius[i] + p.radius[j]), r2 = d.squaredNorm();
            if (r2 >= rs * rs) continue;
            double dist = std::sqrt(r2);
            Vec3 nrm;
            if (dist < 1e-12 * rs) {
              nrm = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
              dist = 0;
            } else {
              nrm = d / dist;
            }
            const double delta = rs - dist;
            worst = std::max(worst, delta / (2 * std::min(p.radius[i], p.radius[j])));
            if (!move) continue;
            // Move the two apart, each inversely to its mass share of the pair's volume.
            const double vi = p.radius[i] * p.radius[i] * p.radius[i];
            const double vj = p.radius[j] * p.radius[j] * p.radius[j];
            const double wi = vj / (vi + vj);
            p.x[i] += (kOvershoot * delta * wi) * nrm;
            p.x[j] -= (kOvershoot * delta * (1 - wi)) * nrm;
          }
        }
  }
  return worst;
}

/// Each grain against the fixed bodies: the texture spheres (tex sorted by z) and the wall, then
/// back into [0, L) along z. Returns the largest of worst and the overlap ratios seen here.
double relax_boundary(Particles& p, const std::vector<TextureSphere>& tex, double R, double L, double inflate,
                      bool move, double worst) {
  const std::size_t n = p.size();
  const double halfL = 0.5 * L;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3Array::Ref x = p.x[i];
    const double ri = inflate * p.radius[i];
    // Texture obstacles, sorted by z: only grains near the wall, only spheres within reach in z.
    const double rg = tex.empty() ? 0.0 : tex.front().radius;
    if (!tex.empty() && R - std::sqrt(x.x() * x.x() + x.y() * x.y()) < ri + rg) {
      auto visit = [&](double z0, double z1) {
        auto lo = std::lower_bound(tex.begin(), tex.end(), z0,
                                   [](const TextureSphere& t, double z) { return t.x.z() < z; });
        for (auto it = lo; it != tex.end() && it->x.z() <= z1; ++it) {
          Vec3 d = x - it->x;
          if (d.z() > halfL) d.z() -= L;
          else if (d.z() < -halfL) d.z() += L;
          const double rs = ri + it->radius, r2 = d.squaredNorm();
          if (r2 >= rs * rs) continue;
          const double dist = std::sqrt(r2);
          const double delta = rs - dist;
          worst = std::max(worst, delta / (2 * std::min(ri, it->radius)));
          if (move) x += (kOvershoot * delta / std::max(dist, 1e-300)) * d;
        }
      };
      const double reach = ri + rg;
      visit(x.z() - reach, x.z() + reach);
      if (x.z() - reach < 0) visit(x.z() - reach + L, L);
      if (x.z() + reach > L) visit(0, x.z() + reach - L);
    }
    const double lim = R - ri, rho = std::hypot(x.x(), x.y());
    if (rho > lim) {
      worst = std::max(worst, (rho - lim) / (2 * ri));
      if (move) {
        x.x() *= lim / rho;
        x.y() *= lim / rho;
      }
    }
    x.z() -= L * std::floor(x.z() / L);
    if (x.z() >= L) x.z() = 0;
  }
  return worst;
}

/// One Gauss-Seidel sweep of overlap removal with every grain radius scaled by `inflate`;
/// returns the largest overlap ratio seen (before the moves). With move = false it only measures.
double relax_sweep(Particles& p, const std::vector<TextureSphere>& tex, double R, double L,
                   double cell, Rng& rng, double inflate, bool move) {
  const CellBins g = bin_grains(p, R, L, cell);
  const double worst = relax_pairs(p, g, L, rng, inflate, move);
  return relax_boundary(p, tex, R, L, inflate, move, worst);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

}  // namespace

InitialState make_initial_state(const Scene& s, const std::vector<TextureSphere>& texture) {
  InitialState out;
  Rng rng(s.initial.seed);
  const double R = s.pipe_radius(), L = s.pipe.length;
  const auto counts = s.grain_counts();
  Particles& p = out.particles;
  double volume = 0;
  for (std::size_t sp = 0; sp < counts.size(); ++sp) {
    const double r = 0.5 * s.species[sp].diameter;
    for (std::int64_t k = 0; k < counts[sp]; ++k) {
      // Uniform in the disc of radius R - r (rejection from the square) and along z.
      double x, y;
      do {
        x = rng.uniform(-1, 1);
        y = rng.uniform(-1, 1);
      } while (x * x + y * y > 1);
      p.add(Vec3(x * (R - r), y * (R - r), rng.uniform(0, L)), Vec3::Zero(), r,
            s.species[sp].density, static_cast<std::uint16_t>(sp));
      volume += 4.0 / 3.0 * kPi * r * r * r;
    }
  }
  out.achieved_fraction = volume / (kPi * R * R * L);

  std::vector<TextureSphere> tex = texture;  // sorted by z for the obstacle search
  std::sort(tex.begin(), tex.end(), [](const auto& a, const auto& b) { return a.x.z() < b.x.z(); });
  const double cell = s.d_ref() * 1.0001;
  const int max_sweeps = 20000;
  double worst = 1;
  int sweep = 0;
  // Relax with radii inflated by 2 x tolerance: an overlap below the tolerance at the inflated
  // radii is no overlap at all at the true ones, so the run starts force-free.
  const double inflate = 1 + 2 * kInitialOverlapTolerance;
  for (; sweep < max_sweeps; ++sweep) {
    worst = relax_sweep(p, tex, R, L, cell * inflate, rng, inflate, true);
    if (worst <= kInitialOverlapTolerance) {
      // The last moves were small: measure their result before declaring success.
      worst = relax_sweep(p, tex, R, L, cell * inflate, rng, inflate, false);
      if (worst <= kInitialOverlapTolerance) break;
    }
  }
  out.relaxation_sweeps = sweep;
  out.max_overlap_ratio = std::max(0.0, relax_sweep(p, tex, R, L, cell, rng, 1.0, false));
  if (worst > kInitialOverlapTolerance) {
    throw InputError({{"volume_fraction", fmt(s.volume_fraction),
                       "cannot place " + std::to_string(p.size()) + " grains without overlap in a pipe with D/d = " +
                           fmt(s.pipe.aspect_ratio) + ": after " + std::to_string(sweep) +
                           " relaxation sweeps the largest overlap is still " + fmt(worst) +
                           " of a diameter (tolerance " + fmt(kInitialOverlapTolerance) +
                           "); lower the volume fraction"}});
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double vt = s.initial.radial_speed;
    p.v[i] = Vec3(rng.uniform(-vt, vt), rng.uniform(-vt, vt), 0.0);
  }
  return out;
}

}  // namespace pipeflow
