#include "engine/observers.hpp"

#include <algorithm>
#include <cmath>

namespace pipeflow {

Recorder::Recorder(const Scene& s) {
  maps.species = static_cast<int>(s.species.size());
  maps.bins = static_cast<int>(std::ceil(s.pipe.length / s.d_ref() - 1e-9));
  maps.bin_width = s.pipe.length / maps.bins;
}

double mass_flux(const Engine& e) {
  const Particles& p = e.particles();
  double pz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) pz += p.mass[i] * p.v[i].z();
  return -pz / e.scene().pipe.length;
}

void Recorder::record(Engine& e) {
  const Particles& p = e.particles();
  Sample s{};
  s.time = e.time();
  double pz = 0, kt = 0, kr = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    pz += p.mass[i] * p.v[i].z();
    kt += 0.5 * p.mass[i] * p.v[i].squaredNorm();
    kr += 0.5 / p.inv_inertia[i] * p.omega[i].squaredNorm();
  }
  s.momentum_z = pz;
  s.mass_flux = -pz / e.scene().pipe.length;
  s.kinetic_translational = kt;
  s.kinetic_rotational = kr;
  const StepCounters& c = e.last_counters();
  s.pair_contacts = c.pair_contacts;
  s.wall_contacts = c.wall_contacts;
  s.texture_contacts = c.texture_contacts;
  s.wall_force_z = c.wall_force_z;
  s.max_overlap_ratio = e.interval_max_overlap_ratio();
  s.wall_impulse_z = e.interval_wall_impulse_z();
  samples.push_back(s);

  const std::size_t row = maps.times.size();
  maps.times.push_back(s.time);
  maps.data.resize((row + 1) * static_cast<std::size_t>(maps.species * maps.bins), 0.0f);
  float* base = maps.data.data() + row * static_cast<std::size_t>(maps.species * maps.bins);
  const float inv_w = static_cast<float>(1.0 / maps.bin_width);
  for (std::size_t i = 0; i < p.size(); ++i) {
    int b = std::clamp(static_cast<int>(p.x[i].z() / maps.bin_width), 0, maps.bins - 1);
    base[p.species[i] * maps.bins + b] += inv_w;
  }
  e.reset_interval();
}

}  // namespace pipeflow
