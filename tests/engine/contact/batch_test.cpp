// Contact batches (engine/contact/batch.hpp) at every width this CPU runs, against each contact
// written out here one at a time on Eigen vectors, as the force loop did before batches:
// kinematics from the positions, Law::evaluate, force, torques, overlap ratio and approach
// speed. Expected: the same bits for every output and history, since each lane does the
// one-by-one operations in their order, branches are lane selects, and nothing is contracted
// into a multiply-add. Configurations: random overlaps, velocities, spins and histories, with
// histories zero, along the normal and saturated (gross sliding); pairs and texture contacts
// across the periodic seam; every tail length 0 .. W-1 after whole blocks; both laws, with and
// without friction, one species and two.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "engine/contact/batch.hpp"
#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"
#include "engine/particles.hpp"

namespace pipeflow {
namespace {

constexpr double kL = 0.05, kR = 0.006, kDt = 5e-7;  // pipe length and radius [m], step [s]

/// Grains, texture spheres and contacts of one kind, with what the batch reads.
struct Bodies {
  Vec3Array x, v, w;
  std::vector<double> radius;
  std::vector<TextureSphere> texture;
  std::vector<std::uint32_t> tpartner;
  /// Histories: a pair's or texture contact's at its entry k = its index q, the wall's at its
  /// grain (as Particles::wall_spring).
  std::vector<Vec3> spring;
  std::size_t history(ContactKind kind, std::size_t q) const { return kind == ContactKind::Wall ? i[q] : q; }
  std::vector<std::uint32_t> i, j, prm;
};

/// n contacts of kind `kind` between random bodies; `species` 1 or 2.
Bodies make_setup(ContactKind kind, std::size_t n, int species, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  const std::size_t grains = 2 * n + 2;
  Bodies s;
  s.x = Vec3Array(grains), s.v = Vec3Array(grains), s.w = Vec3Array(grains);
  for (std::size_t g = 0; g < grains; ++g) {
    s.radius.push_back(species == 2 && g % 2 ? 0.0018 : 0.0012);
    s.v[g] = Vec3(0.3 * u(rng), 0.3 * u(rng), u(rng));
    s.w[g] = Vec3(80 * u(rng), 80 * u(rng), 80 * u(rng));
  }
  auto unit = [&] {
    const Vec3 d(u(rng), u(rng), u(rng));
    return Vec3(d / d.norm());
  };
  for (std::size_t q = 0; q < n; ++q) {
    const std::uint32_t a = static_cast<std::uint32_t>(2 * q), b = a + 1;
    // Every third contact straddles the periodic seam (z near 0 on one side, near L on the other).
    const bool seam = q % 3 == 0;
    const double z = seam ? 2e-4 * u01(rng) : 0.3 * kL + 0.4 * kL * u01(rng);
    const double overlap = (q % 7 == 0 ? 1e-3 : 1e-2) * u01(rng) * s.radius[a];
    Vec3 n_hat = unit();
    if (kind == ContactKind::Wall) {
      const double phi = 6.283185307179586 * u01(rng), rho = kR - s.radius[a] + overlap;
      s.x[a] = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
      n_hat = Vec3(-std::cos(phi), -std::sin(phi), 0);
    } else {
      s.x[a] = Vec3(0.003 * u(rng), 0.003 * u(rng), z);
      const double rb = kind == ContactKind::Texture ? 0.0012 : s.radius[b];
      Vec3 xb = s.x[a] - (s.radius[a] + rb - overlap) * n_hat;
      if (xb.z() < 0) xb.z() += kL;  // the partner's image across the seam
      if (kind == ContactKind::Texture) {
        s.texture.push_back({xb, rb});
        s.tpartner.push_back(static_cast<std::uint32_t>(s.texture.size() - 1));
      } else {
        s.x[b] = xb;
      }
    }
    // Histories: zero, along the normal (nothing left once projected), saturated, or random.
    Vec3 h = Vec3::Zero();
    if (q % 4 == 1) h = 1e-6 * n_hat;
    else if (q % 4 == 2) h = 5e-4 * unit();
    else if (q % 4 == 3) h = 1e-7 * unit();
    s.i.push_back(a);
    s.j.push_back(b);
    s.spring.resize(grains, Vec3::Zero());  // grains > n: room for every entry and every grain
    s.spring[s.history(kind, q)] = h;
    const int si = species == 2 ? static_cast<int>(a % 2) : 0, sj = species == 2 ? static_cast<int>(b % 2) : 0;
    s.prm.push_back(kind == ContactKind::Pair ? static_cast<std::uint32_t>(si * species + sj) : si);
  }
  return s;
}

/// The coefficients of every species pair (pairs), or per species (wall, texture).
template <class Law>
std::vector<typename Law::Params> coefs(ContactKind kind, int species) {
  Material m;
  m.friction = 0.5;
  const double a_n = 2e-5;  // an A_n of the right size [s]; only brilliantov reads it
  std::vector<typename Law::Params> out;
  const double r[2] = {0.0012, 0.0018};
  auto mass = [](double ri) { return sphere_mass(ri, 2650); };
  for (int a = 0; a < species; ++a) {
    if (kind != ContactKind::Pair) {
      const double rt = kind == ContactKind::Wall ? r[a] : r[a] * 0.0012 / (r[a] + 0.0012);
      out.push_back(Law::params(m, {rt, mass(r[a])}, a_n));
      continue;
    }
    for (int b = 0; b < species; ++b)
      out.push_back(Law::params(m, {r[a] * r[b] / (r[a] + r[b]), mass(r[a]) * mass(r[b]) / (mass(r[a]) + mass(r[b]))}, a_n));
  }
  return out;
}

/// What one contact gives.
struct Out {
  Vec3 f, ti, tj, spring;
  double ratio, approach;
};

/// Contact q written out on Eigen vectors (the force loop before batches).
template <class Law, bool Friction>
Out one_by_one(ContactKind kind, const Bodies& s, std::size_t q, const typename Law::Params& p) {
  const std::uint32_t i = s.i[q], j = s.j[q];
  const double ri = s.radius[i];
  Vec3 nrm;
  double xi, rj = 0.0;
  Vec3 vj = Vec3::Zero(), wj = Vec3::Zero();
  if (kind == ContactKind::Wall) {
    const double x = s.x[i].x(), y = s.x[i].y(), rho = std::sqrt(x * x + y * y);
    nrm = Vec3(-x / rho, -y / rho, 0.0);
    xi = rho - (kR - ri);
  } else {
    const Vec3 xj = kind == ContactKind::Pair ? Vec3(s.x[j]) : s.texture[s.tpartner[q]].x;
    rj = kind == ContactKind::Pair ? s.radius[j] : s.texture[s.tpartner[q]].radius;
    Vec3 d = s.x[i] - xj;
    if (d.z() > 0.5 * kL) d.z() -= kL;
    else if (d.z() < -0.5 * kL) d.z() += kL;
    const double dist = std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
    nrm = d / dist;
    xi = ri + rj - dist;
    if (kind == ContactKind::Pair) vj = s.v[j], wj = s.w[j];
  }
  Vec3 vrel = s.v[i] - vj;
  if (Friction) vrel -= (ri * Vec3(s.w[i]) + rj * wj).cross(nrm);
  const double vn = vrel.dot(nrm);
  Out o;
  o.spring = s.spring[s.history(kind, q)];
  const ContactForce cf = Law::template evaluate<Friction>(p, {xi, -vn, nrm, vrel - vn * nrm}, o.spring, kDt);
  o.f = cf.fn * nrm;
  o.ti = o.tj = Vec3::Zero();
  if (Friction) {
    o.f += cf.ft;
    const Vec3 nxf = nrm.cross(cf.ft);
    o.ti = ri * nxf;
    o.tj = rj * nxf;
  }
  const double rmin = kind == ContactKind::Wall ? ri : std::min(ri, rj);
  o.ratio = xi / (2 * rmin);
  o.approach = -vn;
  return o;
}

template <class Law, ContactKind K, int W, bool Fr, bool Poly>
void batch_at(ContactColumns& c, const BatchInputs<typename Law::Params>& in) {
  evaluate_batch<Law, K, W, Fr, Poly>(c, in);
}
template <class Law, ContactKind K, bool Fr, bool Poly>
__attribute__((target("avx2"))) void batch_avx2(ContactColumns& c, const BatchInputs<typename Law::Params>& in) {
  evaluate_batch<Law, K, 4, Fr, Poly>(c, in);
}
template <class Law, ContactKind K, bool Fr, bool Poly>
__attribute__((target("avx512f"))) void batch_avx512(ContactColumns& c, const BatchInputs<typename Law::Params>& in) {
  evaluate_batch<Law, K, 8, Fr, Poly>(c, in);
}

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same(const Vec3& a, const Vec3& b) { return same(a.x(), b.x()) && same(a.y(), b.y()) && same(a.z(), b.z()); }

/// Every count of contacts up to three whole blocks and each tail, at every width: returns the
/// number of (width, count) cases compared.
template <class Law, ContactKind K, bool Fr, bool Poly>
int check(const std::string& what) {
  int cases = 0;
  for (SimdIsa isa : {SimdIsa::Scalar, SimdIsa::Sse2, SimdIsa::Avx2, SimdIsa::Avx512}) {
    if (!cpu_supports(isa)) continue;
    const int width[] = {1, 2, 4, 8};
    const int wd = width[static_cast<int>(isa)];
    for (int tail = 0; tail < wd; ++tail) {
      const std::size_t n = static_cast<std::size_t>(3 * wd + tail);
      Bodies s = make_setup(K, n, Poly ? 2 : 1, static_cast<unsigned>(1000 * wd + tail));
      const auto table = coefs<Law>(K, Poly ? 2 : 1);
      std::vector<Out> expected;
      for (std::size_t q = 0; q < n; ++q) expected.push_back(one_by_one<Law, Fr>(K, s, q, table[Poly ? s.prm[q] : 0]));
      ContactBatch b;
      b.reserve(n);
      ContactColumns& c = b[K];
      for (std::size_t q = 0; q < n; ++q) {
        c.i[q] = s.i[q], c.j[q] = s.j[q], c.k[q] = static_cast<std::uint32_t>(q), c.prm[q] = s.prm[q];
      }
      c.n = n;
      const BatchInputs<typename Law::Params> in{std::as_const(s.x).ptr(), std::as_const(s.v).ptr(),
                                                 std::as_const(s.w).ptr(), s.radius.data(),
                                                 reinterpret_cast<const double*>(s.texture.data()),
                                                 s.tpartner.data(), reinterpret_cast<double*>(s.spring.data()),
                                                 table.data(), kDt, kL, kR};
      switch (isa) {
        case SimdIsa::Scalar: batch_at<Law, K, 1, Fr, Poly>(c, in); break;
        case SimdIsa::Sse2: batch_at<Law, K, 2, Fr, Poly>(c, in); break;
        case SimdIsa::Avx2: batch_avx2<Law, K, Fr, Poly>(c, in); break;
        case SimdIsa::Avx512: batch_avx512<Law, K, Fr, Poly>(c, in); break;
      }
      for (std::size_t q = 0; q < n; ++q) {
        const Out& e = expected[q];
        const std::string at = what + " " + to_string(isa) + " n=" + std::to_string(n) + " q=" + std::to_string(q);
        EXPECT_TRUE(same(Vec3(c.fx[q], c.fy[q], c.fz[q]), e.f)) << at << ": force";
        if (Fr) {
          EXPECT_TRUE(same(Vec3(c.tx[q], c.ty[q], c.tz[q]), e.ti)) << at << ": torque on i";
          if (K == ContactKind::Pair) {
            EXPECT_TRUE(same(Vec3(c.ux[q], c.uy[q], c.uz[q]), e.tj)) << at << ": torque on j";
          }
        }
        EXPECT_TRUE(same(s.spring[s.history(K, q)], e.spring)) << at << ": history";
        EXPECT_TRUE(same(c.ratio[q], e.ratio)) << at << ": overlap ratio";
        EXPECT_TRUE(same(c.approach[q], e.approach)) << at << ": approach speed";
        EXPECT_GT(e.ratio, 0.0) << at;  // the setup made a contact
      }
      ++cases;
    }
  }
  return cases;
}

template <class Law>
void check_law(const char* name) {
  int cases = 0;
  cases += check<Law, ContactKind::Pair, true, false>(std::string(name) + " pair");
  cases += check<Law, ContactKind::Pair, false, false>(std::string(name) + " pair frictionless");
  cases += check<Law, ContactKind::Pair, true, true>(std::string(name) + " pair two species");
  cases += check<Law, ContactKind::Wall, true, false>(std::string(name) + " wall");
  cases += check<Law, ContactKind::Wall, true, true>(std::string(name) + " wall two species");
  cases += check<Law, ContactKind::Texture, true, false>(std::string(name) + " texture");
  cases += check<Law, ContactKind::Texture, false, true>(std::string(name) + " texture frictionless two species");
  EXPECT_GE(cases, 7 * 3);  // widths 1 and 2 (tails 0, 0 and 1) run everywhere
}

TEST(ContactBatch, LiggghtsHertzGivesTheOneByOneBitsAtEveryWidthAndTail) { check_law<LiggghtsHertzLaw>("liggghts-hertz"); }
TEST(ContactBatch, BrilliantovGivesTheOneByOneBitsAtEveryWidthAndTail) { check_law<BrilliantovLaw>("brilliantov"); }

TEST(ContactBatch, TheSetupReachesBothSidesOfTheCoulombCap) {
  // The saturated histories (every fourth contact) slide, the others stick: both lanes of the
  // select are compared above.
  Bodies s = make_setup(ContactKind::Pair, 64, 1, 7);
  const auto table = coefs<LiggghtsHertzLaw>(ContactKind::Pair, 1);
  int sliding = 0, sticking = 0;
  for (std::size_t q = 0; q < 64; ++q) {
    const Out o = one_by_one<LiggghtsHertzLaw, true>(ContactKind::Pair, s, q, table[0]);
    Vec3 d = s.x[s.i[q]] - s.x[s.j[q]];
    if (d.z() < -0.5 * kL) d.z() += kL;  // the seam
    const Vec3 n_hat = d.normalized();
    const double fn = o.f.dot(n_hat), ft = (o.f - fn * n_hat).norm();
    (std::fabs(ft - 0.5 * std::fabs(fn)) < 1e-9 * std::fabs(fn) ? sliding : sticking) += 1;
  }
  EXPECT_GT(sliding, 0);
  EXPECT_GT(sticking, 0);
}

}  // namespace
}  // namespace pipeflow
