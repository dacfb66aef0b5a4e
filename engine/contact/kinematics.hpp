// What a contact law sees of one contact, and the helpers both laws share. The laws are written
// once over a number type T: double for one contact, simd::Vd<W> for W contacts in one register
// (engine/simd.hpp). Every operation is the same IEEE operation in the same order at every
// width, branches are lane selects, and the build contracts no multiply-add, so W contacts at
// once give the bits of W contacts one by one (tests/engine/contact/batch_test.cpp).
#pragma once
#include <cmath>

#include "engine/simd.hpp"
#include "engine/types.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // the wide types only cross always-inline calls

namespace pipeflow {

/// A 3-vector of T (components; W contacts' vectors side by side when T is a lane type). The
/// operations are Eigen's on Vector3d, in its order: a dot product is (x x' + y y') + z z'.
template <class T>
struct V3 {
  T x, y, z;
};
template <class T>
[[gnu::always_inline]] inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
[[gnu::always_inline]] inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
[[gnu::always_inline]] inline V3<T> operator-(const V3<T>& a) {
  return {-a.x, -a.y, -a.z};
}
/// s a (Eigen's scalar * vector).
template <class T>
[[gnu::always_inline]] inline V3<T> operator*(T s, const V3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
/// a / s, component by component (Eigen divides; it does not multiply by 1/s).
template <class T>
[[gnu::always_inline]] inline V3<T> operator/(const V3<T>& a, T s) {
  return {a.x / s, a.y / s, a.z / s};
}
template <class T>
[[gnu::always_inline]] inline T dot(const V3<T>& a, const V3<T>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
/// a x b, the products in the order of Eigen's cross() for 3-vectors.
template <class T>
[[gnu::always_inline]] inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class M, class T>
[[gnu::always_inline]] inline V3<T> select(M m, const V3<T>& a, const V3<T>& b) {
  return {simd::select(m, a.x, b.x), simd::select(m, a.y, b.y), simd::select(m, a.z, b.z)};
}
/// T{} + c: the constant c in every lane (c itself when T is double).
template <class T>
[[gnu::always_inline]] inline T constant(double c) {
  return T{} + c;
}
/// Lane-wise square root and |a| for T = double or simd::Vd<W>.
[[gnu::always_inline]] inline double lane_sqrt(double a) { return std::sqrt(a); }
template <class T>
[[gnu::always_inline]] inline T lane_sqrt(T a) {
  return simd::sqrt<sizeof(T) / sizeof(double)>(a);
}
[[gnu::always_inline]] inline double lane_abs(double a) { return std::fabs(a); }
template <class T>
[[gnu::always_inline]] inline T lane_abs(T a) {
  return simd::abs<sizeof(T) / sizeof(double)>(a);
}

inline V3<double> to_v3(const Vec3& a) { return {a.x(), a.y(), a.z()}; }
inline Vec3 to_vec3(const V3<double>& a) { return Vec3(a.x, a.y, a.z); }

/// One contact between body i and body j (j may be the wall or a texture sphere).
template <class T>
struct Kinematics {
  T xi;      ///< overlap xi = R_i + R_j - |r_i - r_j| > 0 [m] (paper Eq. 2)
  T xidot;   ///< overlap rate d(xi)/dt [m/s], > 0 while approaching
  V3<T> n;   ///< unit normal from j to i
  V3<T> vt;  ///< tangential relative velocity of the contact points, i relative to j [m/s]
};

/// The law's answer: force on body i (body j receives the opposite) fn n + ft, with fn >= 0
/// meaning repulsion.
template <class T>
struct Force {
  T fn;
  V3<T> ft;
};

/// One contact as Eigen vectors (the reference paths: engine/reference_step.cpp, impact.cpp).
struct ContactKinematics {
  double xi;     ///< overlap [m]
  double xidot;  ///< overlap rate [m/s]
  Vec3 n;        ///< unit normal from j to i
  Vec3 vt;       ///< tangential relative velocity [m/s]
};
struct ContactForce {
  double fn;
  Vec3 ft;
};

/// Law::evaluate on Eigen vectors: one contact through the law's lane code at T = double.
template <class Law, bool Friction>
ContactForce evaluate_one(const typename Law::Params& p, const ContactKinematics& c, Vec3& spring, double dt) {
  V3<double> s = to_v3(spring);
  const Force<double> f =
      Law::template force<double, Friction>(p, Kinematics<double>{c.xi, c.xidot, to_v3(c.n), to_v3(c.vt)}, s, dt);
  spring = to_vec3(s);
  return {f.fn, to_vec3(f.ft)};
}

/// Rotates a stored tangential history vector into the plane normal to n, keeping its length
/// (the contact plane turns as the bodies roll or slide round each other): h - (h.n) n, scaled
/// back to |h|; a zero history, or one along n, is left as it is or unscaled.
template <class T>
[[gnu::always_inline]] inline V3<T> rotate_into_tangent_plane(const V3<T>& h, const V3<T>& n) {
  const T len2 = dot(h, h);
  const V3<T> p = h - dot(h, n) * n;
  const T new2 = dot(p, p);
  const V3<T> scaled = lane_sqrt(len2 / new2) * p;
  const T zero = constant<T>(0.0);
  return select(len2 == zero, h, select(new2 > zero, scaled, p));
}

}  // namespace pipeflow

#pragma GCC diagnostic pop
