// Observables sampled every sample_interval: mass flux, energies, momentum, contact counts,
// overlaps, wall force, per-species line number densities n_s(z, t), per-species radial number
// densities n_s(rho, t) and the cumulative contact onsets per species.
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

/// Number density per species across the pipe, averaged along it: bin b covers
/// rho^2 in [b, b + 1) * R^2 / bins (bins of equal cross-section area pi R^2 / bins); the value is
/// the grain centres in the annulus / (annulus area * L) [1/m^3]. bins = max(4, ceil(4 (R/d_ref)^2)),
/// so a bin's area is at most one d_ref grain's cross-section (pi d_ref^2 / 4): 25 bins at D/d = 5.
struct RadialMaps {
  int bins = 0;
  double pipe_radius = 0;    ///< R [m]
  double length = 0;         ///< L [m]
  int species = 0;
  std::vector<float> data;   ///< row-major [time][species][bin] (rows as DensityMaps::times), 1/m^3
  /// Width of a bin in rho^2 [m^2].
  double bin_width_rho2() const { return pipe_radius * pipe_radius / bins; }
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
  RadialMaps radial;
  /// Engine::contact_onsets() at each sample: row-major [sample][species], cumulative since t = 0.
  std::vector<ContactOnsets> onsets;
  const ContactOnsets& onsets_at(std::size_t row, int s) const {
    return onsets[row * static_cast<std::size_t>(maps.species) + static_cast<std::size_t>(s)];
  }
};

/// The current mass flux of an engine's grains [kg/s], positive downward.
double mass_flux(const Engine& e);

}  // namespace pipeflow
