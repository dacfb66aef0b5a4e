// Structure-of-arrays particle state: one array per quantity, indexed by the particle's current
// slot (slots are reordered for locality; `id` is the permanent identity). The vectors the grain
// loops stream through (x, v, omega, f, tau) are component arrays (engine/vec3_array.hpp).
#pragma once
#include <cstdint>
#include <vector>

#include "engine/types.hpp"
#include "engine/vec3_array.hpp"

namespace pipeflow {

struct Particles {
  Vec3Array x;        ///< position [m]; z wrapped into [0, L)
  Vec3Array v;        ///< velocity [m/s]
  Vec3Array omega;    ///< angular velocity [rad/s]
  Vec3Array f;        ///< force [N]
  Vec3Array tau;      ///< torque [N m]
  std::vector<Vec3> wall_spring;  ///< tangential history of the cylinder-wall contact
  /// 1 while the grain touches the cylinder wall (as of the last force evaluation), else 0:
  /// the contact-onset test (a contact starts when it is found with the flag 0).
  std::vector<std::uint8_t> wall_touch;
  std::vector<double> radius;     ///< [m]
  std::vector<double> mass;       ///< [kg]
  std::vector<double> inv_mass;   ///< [1/kg]
  std::vector<double> inv_inertia;///< 1 / (2/5 m r^2) [1/(kg m^2)]
  std::vector<std::uint16_t> species;
  std::vector<std::uint32_t> id;

  std::size_t size() const { return x.size(); }
  void add(const Vec3& pos, const Vec3& vel, double r, double density, std::uint16_t sp);
  /// Reorders every array so that new slot k holds old slot order[k].
  void permute(const std::vector<std::uint32_t>& order);
  /// The same, with each array's slots cut into `blocks` ranges gathered on the calling TBB arena
  /// (engine/parallel.hpp). The result does not depend on `blocks`. Each array is gathered into
  /// a temporary that then takes its place, the temporary keeping the replaced storage for the
  /// next array, as the serial reorder always did. (One kept scratch set swapped whole instead
  /// measured 0.89 of the previous build's 2-thread step on scene C: the arrays' placement.)
  void permute(const std::vector<std::uint32_t>& order, std::size_t blocks);
};

/// A fixed sphere of the wall texture.
struct TextureSphere {
  Vec3 x;
  double radius;
};

}  // namespace pipeflow
