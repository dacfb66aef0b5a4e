#include "engine/texture.hpp"

#include <cmath>
#include <string>

#include "engine/rng.hpp"

namespace pipeflow {

namespace {

Vec3 on_wall(double R, double theta, double z) {
  return Vec3(R * std::cos(theta), R * std::sin(theta), z);
}

double periodic_distance2(const Vec3& a, const Vec3& b, double L) {
  Vec3 d = a - b;
  d.z() -= L * std::round(d.z() / L);
  return d.squaredNorm();
}

}  // namespace

std::vector<TextureSphere> make_texture(const Scene& s) {
  const auto& t = s.pipe.texture;
  const double R = s.pipe_radius(), L = s.pipe.length, dg = s.texture_diameter();
  std::vector<TextureSphere> out;
  switch (t.kind) {
    case TextureKind::None:
      break;
    case TextureKind::Helix: {
      // Arc length of one start over L: (L / lambda) sqrt((2 pi R)^2 + lambda^2).
      const double turns = std::round(L / t.pitch);
      const double arc = turns * std::sqrt(4 * kPi * kPi * R * R + t.pitch * t.pitch);
      const auto n = std::max<long long>(1, std::llround(arc / dg));
      for (int st = 0; st < t.starts; ++st)
        for (long long k = 0; k < n; ++k) {
          const double z = L * static_cast<double>(k) / static_cast<double>(n);
          const double theta = 2 * kPi * z / t.pitch + 2 * kPi * st / t.starts;
          out.push_back({on_wall(R, theta, z), 0.5 * dg});
        }
      break;
    }
    case TextureKind::Rings: {
      const auto rings = std::llround(L / t.pitch);
      const auto per_ring = static_cast<long long>(std::floor(2 * kPi * R / dg));
      for (long long j = 0; j < rings; ++j)
        for (long long k = 0; k < per_ring; ++k)
          out.push_back({on_wall(R, 2 * kPi * static_cast<double>(k) / static_cast<double>(per_ring),
                                 static_cast<double>(j) * t.pitch),
                         0.5 * dg});
      break;
    }
    case TextureKind::Random: {
      // Coverage = N pi (d_g/2)^2 / (2 pi R L): the wall area fraction covered by the spheres'
      // cross-sections.
      long long n = t.count;
      if (n == 0) n = std::llround(t.coverage * 2 * kPi * R * L / (kPi * 0.25 * dg * dg));
      Rng rng(t.seed);
      const long long max_tries = 1000 * n + 1000;
      long long tries = 0;
      // Bins along z for the overlap test: width >= dg.
      const int nb = std::max(1, static_cast<int>(L / dg));
      std::vector<std::vector<int>> bins(nb);
      while (static_cast<long long>(out.size()) < n && tries++ < max_tries) {
        Vec3 p = on_wall(R, rng.uniform(0, 2 * kPi), rng.uniform(0, L));
        int b = std::min(nb - 1, static_cast<int>(p.z() / L * nb));
        bool ok = true;
        for (int db = -1; db <= 1 && ok; ++db)
          for (int idx : bins[((b + db) % nb + nb) % nb])
            if (periodic_distance2(p, out[idx].x, L) < dg * dg) {
              ok = false;
              break;
            }
        if (ok) {
          bins[b].push_back(static_cast<int>(out.size()));
          out.push_back({p, 0.5 * dg});
        }
      }
      if (static_cast<long long>(out.size()) < n)
        throw InputError({{"pipe.texture", std::to_string(n) + " spheres",
                           "random texture could not be placed without overlaps: only " +
                               std::to_string(out.size()) + " fit"}});
      break;
    }
  }
  return out;
}

}  // namespace pipeflow
