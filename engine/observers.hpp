// Observables sampled every sample_interval: mass flux, energies, momentum, contact counts,
// overlaps, wall force, and per-species line number densities n_s(z, t).
#pragma once
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "engine/engine.hpp"

namespace pipeflow {

struct Sample {
  double time;               ///< [s]
  double mass_flux;          ///< q = -sum m_i v_z,i / L [kg/s], positive downward
  double momentum_z;         ///< P_z = sum m_i v_z,i [kg m/s]
  double kinetic_translational;  ///< [J]
  double kinetic_rotational;     ///< [J]
  std::int64_t pair_contacts, wall_contacts, texture_contacts;
  double max_overlap_ratio;  ///< largest overlap / diameter since the previous sample
  double wall_force_z;       ///< instantaneous wall + texture force on the grains along z [N]
  double wall_impulse_z;     ///< wall impulse along z since the previous sample [N s]
};

/// Line number density per species: counts per bin / bin width [1/m], bins no wider than d_ref.
struct DensityMaps {
  int bins = 0;
  double bin_width = 0;      ///< [m]
  int species = 0;
  std::vector<double> times; ///< [s], one per row
  std::vector<float> data;   ///< row-major [time][species][bin], in 1/m
  float at(std::size_t row, int s, int bin) const {
    return data[(row * static_cast<std::size_t>(species) + static_cast<std::size_t>(s)) * static_cast<std::size_t>(bins) + static_cast<std::size_t>(bin)];
  }
};

class Recorder {
 public:
  explicit Recorder(const Scene& s);
  /// Records one sample of the engine's current (synchronised) state, then resets the engine's
  /// interval counters.
  void record(Engine& e);
  /// Bit-exact serialisation (for run checkpoints).
  void save(std::ostream& out) const;
  void load(std::istream& in);
  std::vector<Sample> samples;
  DensityMaps maps;
};

/// The current mass flux of an engine's grains [kg/s], positive downward.
double mass_flux(const Engine& e);

}  // namespace pipeflow
