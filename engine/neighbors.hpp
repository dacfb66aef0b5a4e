// Neighbour search shaped for a long thin periodic pipe: a cell grid over the pipe's bounding box
// (periodic along z), a Verlet list with skin in CSR form, contact history kept beside the list
// entries and carried across rebuilds by permanent particle id. Texture spheres are binned
// along z once and never re-binned.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/particles.hpp"

namespace pipeflow {

struct NeighborSettings {
  double pipe_radius;   ///< R [m]
  double length;        ///< L [m]
  double max_radius;    ///< largest grain radius [m]
  double skin;          ///< Verlet skin [m]
};

class NeighborList {
 public:
  void configure(const NeighborSettings& s, const std::vector<TextureSphere>& texture);

  /// Sorts the particles by cell (permuting `p`), rebuilds the pair and texture lists, and
  /// carries every non-zero tangential history over to the new entries.
  void build(Particles& p);

  /// Grain pairs (i < j by slot): entries start[i] .. start[i+1].
  std::vector<std::uint32_t> start, partner;
  std::vector<Vec3> spring;
  /// Grain-texture pairs: entries tstart[i] .. tstart[i+1], tpartner = texture index.
  std::vector<std::uint32_t> tstart, tpartner;
  std::vector<Vec3> tspring;
  /// Positions at the last build (for the skin/2 rebuild criterion).
  std::vector<Vec3> x_at_build;
  std::int64_t builds = 0;

  const std::vector<TextureSphere>& texture() const { return texture_; }
  double skin() const { return s_.skin; }

 private:
  struct History {
    std::uint32_t other;
    Vec3 value;
  };
  void collect_history(const Particles& p);
  NeighborSettings s_{};
  std::vector<TextureSphere> texture_;
  std::vector<std::uint32_t> tbin_start_;  // texture spheres sorted by z bin
  int tbins_ = 1;
  double tbin_width_ = 1;
  int ncx_ = 1, ncz_ = 1;
  double cell_x_ = 1, cell_z_ = 1;
  std::vector<std::uint32_t> cell_start_, cell_of_, order_, count_;
  // History by permanent id (CSR): pair history stored under the smaller id, value as seen by it.
  std::vector<std::uint32_t> hist_start_, thist_start_;
  std::vector<History> hist_, thist_;
};

}  // namespace pipeflow
