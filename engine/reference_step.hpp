// The slow, obviously correct path: all pairs O(N^2), contact history in a std::map keyed by
// permanent ids, no neighbour list, no reordering, no template features (friction and texture
// handled by run-time checks). It is the oracle that the fast Simulation is tested against.
#pragma once
#include <map>
#include <utility>
#include <vector>

#include "engine/engine.hpp"  // ContactOnsets
#include "engine/particles.hpp"
#include "engine/scene.hpp"

namespace pipeflow {

class ReferenceSimulation {
 public:
  ReferenceSimulation(const Scene& scene, Particles p, std::vector<TextureSphere> texture);
  void advance(std::int64_t steps);
  /// Particles in the original (id) order.
  const Particles& particles() const { return p_; }
  /// Contact onsets per species since construction: a contact counts when its history entry is
  /// created (entries of contacts that ended are erased after every evaluation).
  const std::vector<ContactOnsets>& contact_onsets() const { return onsets_; }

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
  /// The history of contact (a, b); `created` tells whether the entry is new (a contact onset).
  Vec3& history(std::map<std::pair<std::uint32_t, std::uint32_t>, History>& m, std::uint32_t a, std::uint32_t b,
                bool& created);
  std::map<std::pair<std::uint32_t, std::uint32_t>, History> pair_hist_, tex_hist_, wall_hist_;
  std::int64_t evaluation_ = 0;
  std::vector<ContactOnsets> onsets_;
};

}  // namespace pipeflow
