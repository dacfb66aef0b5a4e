#include "sweep/derived_results.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "engine/types.hpp"

namespace pipeflow {

analysis::DensityMap to_density_map(const db::SpaceTimeMap& m) {
  analysis::DensityMap d;
  d.rows = m.rows;
  d.cols = m.cols;
  d.t0 = m.t0;
  d.dt = m.dt;
  d.z0 = m.z0;
  d.dz = m.dz;
  d.data.assign(m.data.begin(), m.data.end());
  return d;
}

std::vector<analysis::DensityMap> species_maps(const std::vector<db::SpaceTimeMap>& maps) {
  return numbered_maps(maps, "density_s");
}

std::vector<analysis::DensityMap> numbered_maps(const std::vector<db::SpaceTimeMap>& maps, const std::string& prefix) {
  std::vector<analysis::DensityMap> out;
  for (int s = 0;; ++s) {
    const std::string name = prefix + std::to_string(s);
    const db::SpaceTimeMap* found = nullptr;
    for (const auto& m : maps)
      if (m.name == name) found = &m;
    if (!found) break;
    out.push_back(to_density_map(*found));
  }
  return out;
}

double texture_turns(const Scene& s) {
  const auto& t = s.pipe.texture;
  switch (t.kind) {
    case TextureKind::None: return 0;
    case TextureKind::Helix: return t.starts * std::round(s.pipe.length / t.pitch);
    case TextureKind::Rings: return static_cast<double>(std::llround(s.pipe.length / t.pitch));
    case TextureKind::Random: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::map<std::string, double> analyze_stored_run(const Scene& scene, const std::vector<db::SeriesColumn>& series,
                                                 const std::vector<db::SpaceTimeMap>& maps,
                                                 const std::map<std::string, double>& scalars,
                                                 const std::string& stop_reason) {
  analysis::RunInput in;
  for (const auto& c : series) {
    if (c.name == "time") in.time = c.values;
    else if (c.name == "mass_flux") in.mass_flux = c.values;
    else if (c.name == "texture_contacts") in.texture_contacts = c.values;
  }
  if (in.mass_flux.size() != in.time.size()) in.mass_flux.resize(in.time.size(), 0.0);
  in.species_maps = species_maps(maps);
  in.radial_maps = numbered_maps(maps, "radial_s");
  // Cumulative contact onsets per species: all three columns of every species, or none.
  const std::size_t ns = scene.species.size();
  for (std::size_t sp = 0; sp < ns; ++sp) {
    analysis::OnsetSeries o;
    const std::string suffix = "_s" + std::to_string(sp);
    for (const auto& c : series) {
      if (c.name == "onsets_grain" + suffix) o.grain = c.values;
      else if (c.name == "onsets_wall" + suffix) o.wall = c.values;
      else if (c.name == "onsets_texture" + suffix) o.texture = c.values;
    }
    if (o.grain.size() != in.time.size() || o.wall.size() != in.time.size() || o.texture.size() != in.time.size()) {
      in.onsets.clear();
      break;
    }
    in.onsets.push_back(std::move(o));
  }
  for (const auto& sp : scene.species) in.species_diameters.push_back(sp.diameter);
  in.t_start = scene.time.transient;
  in.length = scene.pipe.length;
  in.pipe_diameter = scene.pipe_diameter();
  in.gravity = kGravity;
  const auto counts = scene.grain_counts();
  double mass = 0, particles = 0;
  for (std::size_t s = 0; s < counts.size(); ++s) {
    const double d = scene.species[s].diameter;
    mass += static_cast<double>(counts[s]) * scene.species[s].density * std::numbers::pi * d * d * d / 6;
    particles += static_cast<double>(counts[s]);
    in.species_grains.push_back(static_cast<double>(counts[s]));
  }
  auto it = scalars.find("total_mass");
  in.mass = it != scalars.end() && std::isfinite(it->second) && it->second > 0 ? it->second : mass;
  it = scalars.find("particles");
  in.particles = it != scalars.end() && std::isfinite(it->second) && it->second > 0 ? it->second : particles;
  in.texture_turns = texture_turns(scene);
  in.stopped_jammed = stop_reason == "jammed";
  return analysis::analyze_run(in);
}

}  // namespace pipeflow
