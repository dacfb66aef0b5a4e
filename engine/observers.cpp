#include "engine/observers.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace pipeflow {

Recorder::Recorder(const Scene& s) {
  maps.species = static_cast<int>(s.species.size());
  maps.bins = static_cast<int>(std::ceil(s.pipe.length / s.d_ref() - 1e-9));
  maps.bin_width = s.pipe.length / maps.bins;
  radial.species = maps.species;
  radial.pipe_radius = s.pipe_radius();
  radial.length = s.pipe.length;
  const double rr = s.pipe_radius() / s.d_ref();
  radial.bins = std::max(4, static_cast<int>(std::ceil(4 * rr * rr - 1e-9)));
}

double mass_flux(const Engine& e) {
  const Particles& p = e.particles();
  double pz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) pz += p.mass[i] * e.velocity(i).z();
  return -pz / e.scene().pipe.length;
}

void Recorder::record(Engine& e) {
  const Particles& p = e.particles();
  Sample s{};
  s.time = e.time();
  double pz = 0, kt = 0, kr = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 v = e.velocity(i), w = e.angular_velocity(i);
    pz += p.mass[i] * v.z();
    kt += 0.5 * p.mass[i] * v.squaredNorm();
    kr += 0.5 / p.inv_inertia[i] * w.squaredNorm();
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

  // Radial profile: bin = floor(bins rho^2 / R^2), one grain adds 1 / (pi (R^2 / bins) L) [1/m^3].
  radial.data.resize((row + 1) * static_cast<std::size_t>(radial.species * radial.bins), 0.0f);
  float* rbase = radial.data.data() + row * static_cast<std::size_t>(radial.species * radial.bins);
  const double inv_r2 = 1.0 / (radial.pipe_radius * radial.pipe_radius);
  const float per_grain = static_cast<float>(1.0 / (kPi * radial.bin_width_rho2() * radial.length));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = (p.x[i].x() * p.x[i].x() + p.x[i].y() * p.x[i].y()) * inv_r2;  // rho^2 / R^2
    const int b = std::clamp(static_cast<int>(w * radial.bins), 0, radial.bins - 1);
    rbase[p.species[i] * radial.bins + b] += per_grain;
  }
  const auto& on = e.contact_onsets();
  onsets.insert(onsets.end(), on.begin(), on.end());
  e.reset_interval();
}

}  // namespace pipeflow

namespace pipeflow {

namespace {
template <class T>
void put_vector(std::ostream& o, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void get_vector(std::istream& i, std::vector<T>& v) {
  std::uint64_t n = 0;
  i.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!i || n > (1ull << 34)) throw std::runtime_error("recorder checkpoint corrupt");
  v.resize(n);
  i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!i) throw std::runtime_error("recorder checkpoint truncated");
}
}  // namespace

void Recorder::save(std::ostream& out) const {
  put_vector(out, samples);
  put_vector(out, maps.times);
  put_vector(out, maps.data);
  put_vector(out, radial.data);
  put_vector(out, onsets);
}

void Recorder::load(std::istream& in) {
  get_vector(in, samples);
  get_vector(in, maps.times);
  get_vector(in, maps.data);
  get_vector(in, radial.data);
  get_vector(in, onsets);
  const std::size_t rows = maps.times.size();
  if (maps.data.size() != rows * static_cast<std::size_t>(maps.species * maps.bins) ||
      radial.data.size() != rows * static_cast<std::size_t>(radial.species * radial.bins) ||
      onsets.size() != rows * static_cast<std::size_t>(maps.species) || samples.size() != rows)
    throw std::runtime_error("recorder checkpoint does not match the scene");
}

}  // namespace pipeflow
