#include "sweep/run_results.hpp"

#include <string>

#include "sweep/derived_results.hpp"
#include "sweep/scene_run.hpp"

namespace pipeflow {

const char* const kEngineVersion = "pipeflow " PIPEFLOW_VERSION;

db::RunResults results_of(const SceneRunner& r, const Scene& scene) {
  db::RunResults out;
  const RunSummary s = r.summary();
  out.scalars = {{"mass_flux_mean", s.mass_flux.mean},
                 {"mass_flux_stderr", s.mass_flux.stderr_},
                 {"mass_flux_final", s.mass_flux_final},
                 {"max_overlap_ratio", s.max_overlap_ratio},
                 {"particles", static_cast<double>(s.particles)},
                 {"texture_spheres", static_cast<double>(s.texture_spheres)},
                 {"total_mass", s.total_mass},
                 {"sim_time", s.sim_time},
                 {"dt", s.dt},
                 {"dt_max", s.dt_max},
                 {"max_approach_speed", s.max_approach_speed},
                 {"steps", static_cast<double>(s.steps)},
                 {"achieved_volume_fraction", s.achieved_volume_fraction},
                 {"dissipation_a_n", s.dissipation_a_n}};
  out.stop_reason = s.stop_reason;
  out.wall_seconds = s.wall_seconds;
  out.engine_version = kEngineVersion;
  const auto& samples = r.recorder().samples;
  auto column = [&](const char* name, auto get) {
    db::SeriesColumn c{name, {}};
    c.values.reserve(samples.size());
    for (const auto& x : samples) c.values.push_back(static_cast<double>(get(x)));
    out.series.push_back(std::move(c));
  };
  column("time", [](const Sample& x) { return x.time; });
  column("mass_flux", [](const Sample& x) { return x.mass_flux; });
  column("momentum_z", [](const Sample& x) { return x.momentum_z; });
  column("kinetic_translational", [](const Sample& x) { return x.kinetic_translational; });
  column("kinetic_rotational", [](const Sample& x) { return x.kinetic_rotational; });
  column("pair_contacts", [](const Sample& x) { return x.pair_contacts; });
  column("wall_contacts", [](const Sample& x) { return x.wall_contacts; });
  column("texture_contacts", [](const Sample& x) { return x.texture_contacts; });
  column("max_overlap_ratio", [](const Sample& x) { return x.max_overlap_ratio; });
  column("wall_force_z", [](const Sample& x) { return x.wall_force_z; });
  column("wall_impulse_z", [](const Sample& x) { return x.wall_impulse_z; });
  // Cumulative contact onsets of each species' grains since t = 0, by partner (docs/schema.md).
  const Recorder& rec = r.recorder();
  for (int sp = 0; sp < rec.maps.species; ++sp) {
    const std::string suffix = "_s" + std::to_string(sp);
    for (int kind = 0; kind < 3; ++kind) {
      static const char* const names[] = {"onsets_grain", "onsets_wall", "onsets_texture"};
      db::SeriesColumn c{names[kind] + suffix, {}};
      c.values.reserve(samples.size());
      for (std::size_t row = 0; row < samples.size(); ++row) {
        const ContactOnsets& o = rec.onsets_at(row, sp);
        c.values.push_back(static_cast<double>(kind == 0 ? o.grain : kind == 1 ? o.wall : o.texture));
      }
      out.series.push_back(std::move(c));
    }
  }
  const DensityMaps& m = r.recorder().maps;
  for (int sp = 0; sp < m.species; ++sp) {
    db::SpaceTimeMap map;
    map.name = "density_s" + std::to_string(sp);
    map.rows = static_cast<int>(m.times.size());
    map.cols = m.bins;
    map.t0 = m.times.empty() ? 0 : m.times.front();
    map.dt = scene.sample_spacing();  // actual row spacing
    map.z0 = 0.5 * m.bin_width;
    map.dz = m.bin_width;
    for (std::size_t row = 0; row < m.times.size(); ++row)
      for (int b = 0; b < m.bins; ++b) map.data.push_back(m.at(row, sp, b));
    out.maps.push_back(std::move(map));
  }
  // Radial profiles n_s(rho, t) [1/m^3]: the map's axis is rho^2, column j covering
  // [j dz, (j + 1) dz) with dz = R^2 / cols [m^2], z0 = dz / 2 (docs/schema.md).
  const RadialMaps& rm = rec.radial;
  for (int sp = 0; sp < rm.species; ++sp) {
    db::SpaceTimeMap map;
    map.name = "radial_s" + std::to_string(sp);
    map.rows = static_cast<int>(m.times.size());
    map.cols = rm.bins;
    map.t0 = m.times.empty() ? 0 : m.times.front();
    map.dt = scene.sample_spacing();
    map.dz = rm.bin_width_rho2();
    map.z0 = 0.5 * map.dz;
    for (std::size_t row = 0; row < m.times.size(); ++row)
      for (int b = 0; b < rm.bins; ++b) map.data.push_back(rm.at(row, sp, b));
    out.maps.push_back(std::move(map));
  }
  // Derived results (flux trend, regime, wave speed, segregation, texture frequency), the same
  // function `pipeflow analyze` recomputes them with (docs/analysis.md).
  for (const auto& [name, value] : analyze_stored_run(scene, out.series, out.maps, out.scalars, out.stop_reason))
    out.scalars[name] = value;
  return out;
}

}  // namespace pipeflow
