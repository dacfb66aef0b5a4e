// The slow, obviously correct path: all pairs O(N^2), contact history in a std::map keyed by
// permanent ids, no neighbour list, no reordering, no template features (friction and texture
// handled by run-time checks). It is the oracle that the fast Simulation is tested against.
#pragma once
#include <map>
#include <utility>
#include <vector>

#include "engine/particles.hpp"
#include "engine/scene.hpp"

namespace pipeflow {

class ReferenceSimulation {
 public:
  ReferenceSimulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture);
  void advance(std::int64_t steps);
  /// Particles in the original (id) order.
  const Particles& particles() const { return p_; }

 private:
  void forces();
  Scene scene_;
  Particles p_;
  std::vector<TextureSphere> tex_;
  double a_n_;
  /// A contact's history and the force evaluation that last saw it in contact.
  struct History {
    Vec3 value = Vec3::Zero();
    std::int64_t seen = -1;
  };
  Vec3& history(std::map<std::pair<std::uint32_t, std::uint32_t>, History>& m, std::uint32_t a, std::uint32_t b);
  std::map<std::pair<std::uint32_t, std::uint32_t>, History> pair_hist_, tex_hist_, wall_hist_;
  std::int64_t evaluation_ = 0;
};

}  // namespace pipeflow
