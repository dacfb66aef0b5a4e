// What a contact law sees of one contact, and the one helper both laws share (keeping the
// tangential history in the current tangent plane).
#pragma once
#include <cmath>

#include "engine/types.hpp"

namespace pipeflow {

/// One contact between body i and body j (j may be the wall or a texture sphere).
struct ContactKinematics {
  double xi;     ///< overlap xi = R_i + R_j - |r_i - r_j| > 0 [m] (paper Eq. 2)
  double xidot;  ///< overlap rate d(xi)/dt [m/s], > 0 while approaching
  Vec3 n;        ///< unit normal from j to i
  Vec3 vt;       ///< tangential relative velocity of the contact points, i relative to j [m/s]
};

/// Force on body i (body j receives the opposite): fn along n (>= 0 means repulsion) plus ft.
struct ContactForce {
  double fn;
  Vec3 ft;
};

/// Forgets the tangential history of a contact that is over (or never made). Reads before it
/// writes: most listed pairs are apart and their history is already zero.
inline void clear_history(Vec3& h) {
  if (h.x() != 0 || h.y() != 0 || h.z() != 0) h.setZero();
}

/// a x b, written out as Eigen's cross() computes it for 3-vectors (the same products in the same
/// order, so the same bits) but always inlined: the step loop is compiled once per instruction
/// set (simulation.hpp), and a helper left out of line would run the baseline build's code.
[[gnu::always_inline]] inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
}

/// Rotates a stored tangential history vector into the plane normal to n, keeping its length
/// (the contact plane turns as the bodies roll or slide round each other). Always inlined, as
/// cross() above.
[[gnu::always_inline]] inline void rotate_into_tangent_plane(Vec3& h, const Vec3& n) {
  const double len2 = h.squaredNorm();
  if (len2 == 0.0) return;
  h -= h.dot(n) * n;
  const double new2 = h.squaredNorm();
  if (new2 > 0.0) h *= std::sqrt(len2 / new2);
}

}  // namespace pipeflow
