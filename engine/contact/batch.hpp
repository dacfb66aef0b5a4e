// Contact batches: the force loop's scan writes the contacts it finds here (which bodies touch,
// one column per index), and evaluate_batch() computes their kinematics and contact law W per
// instruction (engine/simd.hpp), writing forces and torques to columns that the loop then adds
// in list order (engine/force_loop.hpp). A contact's kinematics and law are the same IEEE
// operations in the same order at every width, so a batch gives the bits of its contacts
// evaluated one by one (tests/engine/contact/batch_test.cpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "engine/contact/kinematics.hpp"
#include "engine/simd.hpp"
#include "engine/vec3_array.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // the wide types only cross always-inline calls

namespace pipeflow {

/// Which body a grain touches: another grain, the cylinder wall, a texture sphere.
enum class ContactKind { Pair, Wall, Texture };

/// The contacts of one kind found since the last evaluation, as columns of `capacity` entries.
/// The scan writes only which bodies touch; evaluate_batch finds the geometry again from the
/// positions (the scan's operations, so its values).
struct ContactColumns {
  // Written by the scan.
  std::uint32_t *i, *j, *k, *prm;  ///< grain; partner grain (pairs); list entry (pairs, textures; the wall's history is i's); coefficients' index (poly)
  // Written by evaluate_batch.
  double *fx, *fy, *fz;  ///< force on grain i [N]
  double *tx, *ty, *tz;  ///< r_i n x F_t, subtracted from the torque on i [N m]
  double *ux, *uy, *uz;  ///< r_j n x F_t, subtracted from the torque on j (pairs) [N m]
  double *ratio;         ///< overlap / (2 min(r_i, r_j))
  double *approach;      ///< overlap rate d(xi)/dt [m/s]
  std::size_t n = 0;     ///< contacts held
  std::size_t capacity = 0;
  /// i[n] = kEnd: the mark after the last contact (i has room for it).
  void mark_end() { i[n] = kEnd; }
  static constexpr std::uint32_t kEnd = UINT32_MAX;
};

/// The three kinds' columns, in storage kept from batch to batch (grown, never shrunk).
class ContactBatch {
 public:
  ContactBatch() = default;
  ContactBatch(const ContactBatch&) = delete;
  ContactBatch& operator=(const ContactBatch&) = delete;
  ContactBatch(ContactBatch&& o) noexcept { *this = std::move(o); }
  ContactBatch& operator=(ContactBatch&& o) noexcept {
    store_ = std::move(o.store_);
    for (int c = 0; c < 3; ++c) cols_[c] = o.cols_[c];
    return *this;
  }

  ContactColumns& operator[](ContactKind kind) { return cols_[static_cast<int>(kind)]; }
  std::size_t capacity() const { return cols_[0].capacity; }
  /// Room for n contacts of each kind; the columns must be empty (their pointers change).
  void reserve(std::size_t n) {
    if (n <= capacity()) return;
    n = (n + kVec3Pad - 1) / kVec3Pad * kVec3Pad;
    // Index columns get kVec3Pad more entries: room for the end mark apply_batch stops at.
    constexpr std::size_t kIndexCols = 4, kDoubleCols = 11;
    const std::size_t ni = n + kVec3Pad;
    const std::size_t per_kind = kIndexCols * ni / 2 + kDoubleCols * n;  // in doubles
    store_.assign(3 * per_kind, 0.0);
    double* p = store_.data();
    for (ContactColumns& c : cols_) {
      auto idx = [&p, ni] {
        auto* q = reinterpret_cast<std::uint32_t*>(p);
        p += ni / 2;
        return q;
      };
      auto col = [&p, n] {
        double* q = p;
        p += n;
        return q;
      };
      c.i = idx(), c.j = idx(), c.k = idx(), c.prm = idx();
      c.fx = col(), c.fy = col(), c.fz = col(), c.tx = col(), c.ty = col(), c.tz = col();
      c.ux = col(), c.uy = col(), c.uz = col(), c.ratio = col(), c.approach = col();
      c.n = 0;
      c.capacity = n;
    }
  }

 private:
  std::vector<double, CacheLineAllocator<double>> store_;
  ContactColumns cols_[3];
};

/// What a contact reads of the grains and the bodies, and writes of the histories.
template <class Coefs>
struct BatchInputs {
  Vec3Ptr<const double> x, v, w;  ///< grain positions, velocities and angular velocities
  const double* radius;           ///< grain radii [m]
  const double* texture;          ///< texture spheres as (x, y, z, radius) (TextureSphere)
  const std::uint32_t* tpartner;  ///< texture list entry -> texture sphere
  double* spring;                 ///< the kind's histories, Vec3 after Vec3 (3 doubles each)
  const Coefs* coefs;             ///< the kind's coefficients (indexed by prm when poly, else [0])
  double dt;                      ///< time step [s]
  double length;                  ///< pipe length L [m] (the z period)
  double pipe_radius;             ///< R [m]
};

namespace batch {

template <int W>
using Vd = simd::Vd<W>;

/// W lanes of base[idx[l] * stride + c].
template <int W>
[[gnu::always_inline]] inline Vd<W> gather(const double* base, const std::uint32_t* idx, std::size_t stride = 1,
                                           std::size_t c = 0) {
  if constexpr (W == 1) {
    return base[idx[0] * stride + c];
  } else {
    Vd<W> r;
    for (int l = 0; l < W; ++l) r[l] = base[idx[l] * stride + c];
    return r;
  }
}
template <int W>
[[gnu::always_inline]] inline void scatter(double* base, const std::uint32_t* idx, std::size_t stride,
                                           std::size_t c, Vd<W> v) {
  if constexpr (W == 1) {
    base[idx[0] * stride + c] = v;
  } else {
    for (int l = 0; l < W; ++l) base[idx[l] * stride + c] = v[l];
  }
}
template <int W>
[[gnu::always_inline]] inline V3<Vd<W>> gather3(Vec3Ptr<const double> a, const std::uint32_t* idx) {
  return {gather<W>(a.x, idx), gather<W>(a.y, idx), gather<W>(a.z, idx)};
}
template <int W>
[[gnu::always_inline]] inline void store3(double* x, double* y, double* z, std::size_t q, const V3<Vd<W>>& v) {
  simd::store<W>(x + q, v.x);
  simd::store<W>(y + q, v.y);
  simd::store<W>(z + q, v.z);
}

/// d = x_i - x_j with z by minimum image in a pipe of length L (the scan's operations) [m].
template <int W>
[[gnu::always_inline]] inline V3<Vd<W>> minimum_image(V3<Vd<W>> d, double length) {
  const Vd<W> L = simd::splat<W>(length), half = simd::splat<W>(0.5 * length);
  d.z = simd::select(d.z > half, d.z - L, simd::select(d.z < -half, d.z + L, d.z));
  return d;
}

/// A law's coefficients for W contacts: lane l from coefs[prm[l]] (poly), else coefs[0] in
/// every lane. Coefs<T> is a struct of T only, so it is read and written as T[fields].
template <int W, bool Poly, template <class> class Coefs>
[[gnu::always_inline]] inline Coefs<Vd<W>> coefs_for(const Coefs<double>* table, const std::uint32_t* prm) {
  constexpr std::size_t fields = sizeof(Coefs<double>) / sizeof(double);
  static_assert(sizeof(Coefs<Vd<W>>) == fields * sizeof(Vd<W>));
  const double* t = reinterpret_cast<const double*>(table);
  Vd<W> lanes[fields];
  for (std::size_t f = 0; f < fields; ++f)
    lanes[f] = Poly ? gather<W>(t, prm, fields, f) : simd::splat<W>(t[f]);
  Coefs<Vd<W>> out;
  std::memcpy(&out, lanes, sizeof out);
  return out;
}

/// Contacts q .. q+W-1 of one kind: kinematics, law, outputs (ContactColumns) and histories.
/// Pairs: n = d / |d|, xi = (r_i + r_j) - |d|, v = v_i - v_j - (r_i w_i + r_j w_j) x n (paper
/// Eq. 2). Fixed bodies: the same with v_j = w_j = 0 and r_j = 0 in the rotation term; the wall's
/// n = -(x, y, 0) / rho and xi = rho - (R - r_i), a texture's n = d / |d| and xi = (r_i + r_t) - |d|.
template <class Law, ContactKind K, int W, bool Friction, bool Poly>
[[gnu::always_inline]] inline void evaluate_lanes(ContactColumns& c, std::size_t q,
                                                  const BatchInputs<typename Law::Params>& in) {
  using T = Vd<W>;
  const T zero = simd::splat<W>(0.0);
  const V3<T> zero3{zero, zero, zero};
  const std::uint32_t* i = c.i + q;
  const T ri = gather<W>(in.radius, i);
  V3<T> n;
  T xi, rj = zero;
  if constexpr (K == ContactKind::Wall) {
    const T x = gather<W>(in.x.x, i), y = gather<W>(in.x.y, i);
    const T lim = simd::splat<W>(in.pipe_radius) - ri;
    const T rho = simd::sqrt<W>(x * x + y * y);
    n = {-x / rho, -y / rho, zero};
    xi = rho - lim;
  } else {
    V3<T> d;
    if constexpr (K == ContactKind::Pair) {
      d = minimum_image<W>(gather3<W>(in.x, i) - gather3<W>(in.x, c.j + q), in.length);
      rj = Poly ? gather<W>(in.radius, c.j + q) : ri;
    } else {
      std::uint32_t t[W];
      for (int l = 0; l < W; ++l) t[l] = in.tpartner[c.k[q + l]];
      const V3<T> xt{gather<W>(in.texture, t, 4, 0), gather<W>(in.texture, t, 4, 1), gather<W>(in.texture, t, 4, 2)};
      d = minimum_image<W>(gather3<W>(in.x, i) - xt, in.length);
      rj = gather<W>(in.texture, t, 4, 3);
    }
    const T dist = simd::sqrt<W>(dot(d, d));
    n = d / dist;
    xi = ri + rj - dist;
  }
  // Relative velocity of the contact points, i against j [m/s].
  V3<T> v;
  if constexpr (K == ContactKind::Pair) {
    v = gather3<W>(in.v, i) - gather3<W>(in.v, c.j + q);
    if constexpr (Friction) v = v - cross(ri * gather3<W>(in.w, i) + rj * gather3<W>(in.w, c.j + q), n);
  } else {
    v = gather3<W>(in.v, i) - zero3;
    if constexpr (Friction) v = v - cross(ri * gather3<W>(in.w, i) + zero * zero3, n);
  }
  const T vn = dot(v, n);
  const Kinematics<T> kin{xi, -vn, n, v - vn * n};
  // The wall's history is the grain's own (Particles::wall_spring[i]).
  const std::uint32_t* k = K == ContactKind::Wall ? i : c.k + q;
  V3<T> spring = zero3;
  if constexpr (Friction)
    spring = {gather<W>(in.spring, k, 3, 0), gather<W>(in.spring, k, 3, 1), gather<W>(in.spring, k, 3, 2)};
  const auto coefs = coefs_for<W, Poly, Law::template Coefs>(in.coefs, c.prm + q);
  const Force<T> f = Law::template force<T, Friction>(coefs, kin, spring, simd::splat<W>(in.dt));
  V3<T> force = f.fn * n;
  if constexpr (Friction) {
    scatter<W>(in.spring, k, 3, 0, spring.x);
    scatter<W>(in.spring, k, 3, 1, spring.y);
    scatter<W>(in.spring, k, 3, 2, spring.z);
    force = force + f.ft;
    // Torque on each body: (contact point - centre) x F_t = -r n x F_t (same sign for both).
    const V3<T> nxf = cross(n, f.ft);
    store3<W>(c.tx, c.ty, c.tz, q, ri * nxf);
    if constexpr (K == ContactKind::Pair) store3<W>(c.ux, c.uy, c.uz, q, rj * nxf);
  }
  store3<W>(c.fx, c.fy, c.fz, q, force);
  const T two = simd::splat<W>(2.0);
  if constexpr (K == ContactKind::Wall) simd::store<W>(c.ratio + q, xi / (two * ri));
  else simd::store<W>(c.ratio + q, xi / (two * simd::min<W>(ri, rj)));
  simd::store<W>(c.approach + q, kin.xidot);
}

}  // namespace batch

/// Every contact held in c: W at a time, then the last n mod W one by one (the same code at
/// width 1, so the same bits).
template <class Law, ContactKind K, int W, bool Friction, bool Poly>
[[gnu::always_inline]] inline void evaluate_batch(ContactColumns& c, const BatchInputs<typename Law::Params>& in) {
  std::size_t q = 0;
  if constexpr (W > 1)
    for (; q + W <= c.n; q += W) batch::evaluate_lanes<Law, K, W, Friction, Poly>(c, q, in);
  for (; q < c.n; ++q) batch::evaluate_lanes<Law, K, 1, Friction, Poly>(c, q, in);
}

}  // namespace pipeflow

#pragma GCC diagnostic pop
