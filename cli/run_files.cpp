#include "cli/run_files.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace pipeflow {

namespace {
std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f.precision(17);
  return f;
}
}  // namespace

void write_run_files(const std::string& dir, const Scene& scene, const RunOutcome& run) {
  std::filesystem::create_directories(dir);
  {
    auto f = open_out(dir + "/timeseries.csv");
    f << "time,mass_flux,momentum_z,kinetic_translational,kinetic_rotational,pair_contacts,"
         "wall_contacts,texture_contacts,max_overlap_ratio,wall_force_z,wall_impulse_z\n";
    for (const auto& s : run.recorder.samples)
      f << s.time << ',' << s.mass_flux << ',' << s.momentum_z << ',' << s.kinetic_translational
        << ',' << s.kinetic_rotational << ',' << s.pair_contacts << ',' << s.wall_contacts << ','
        << s.texture_contacts << ',' << s.max_overlap_ratio << ',' << s.wall_force_z << ','
        << s.wall_impulse_z << '\n';
  }
  const DensityMaps& m = run.recorder.maps;
  for (int sp = 0; sp < m.species; ++sp) {
    auto f = open_out(dir + "/density_s" + std::to_string(sp) + ".csv");
    f.precision(7);
    f << "time";
    for (int b = 0; b < m.bins; ++b) f << ",z=" << (b + 0.5) * m.bin_width;
    f << '\n';
    for (std::size_t row = 0; row < m.times.size(); ++row) {
      f << m.times[row];
      for (int b = 0; b < m.bins; ++b) f << ',' << m.at(row, sp, b);
      f << '\n';
    }
  }
  // Radial profiles n_s(rho, t) [1/m^3] in equal-area bins, labelled by the bin's centre in rho^2
  // [m^2] (as `export` and docs/schema.md).
  const RadialMaps& rm = run.recorder.radial;
  for (int sp = 0; sp < rm.species; ++sp) {
    auto f = open_out(dir + "/radial_s" + std::to_string(sp) + ".csv");
    f.precision(7);
    f << "time";
    for (int b = 0; b < rm.bins; ++b) f << ",rho2=" << (b + 0.5) * rm.bin_width_rho2();
    f << '\n';
    for (std::size_t row = 0; row < m.times.size(); ++row) {
      f << m.times[row];
      for (int b = 0; b < rm.bins; ++b) f << ',' << rm.at(row, sp, b);
      f << '\n';
    }
  }
  // Cumulative contact onsets per species since t = 0, by partner (docs/analysis.md).
  {
    auto f = open_out(dir + "/onsets.csv");
    f << "time";
    for (int sp = 0; sp < m.species; ++sp)
      for (const char* kind : {"grain", "wall", "texture"}) f << ",onsets_" << kind << "_s" << sp;
    f << '\n';
    for (std::size_t row = 0; row < run.recorder.samples.size(); ++row) {
      f << run.recorder.samples[row].time;
      for (int sp = 0; sp < m.species; ++sp) {
        const ContactOnsets& o = run.recorder.onsets_at(row, sp);
        f << ',' << o.grain << ',' << o.wall << ',' << o.texture;
      }
      f << '\n';
    }
  }
  {
    auto f = open_out(dir + "/texture.csv");
    f << "x,y,z,radius\n";
    for (const auto& t : run.texture)
      f << t.x.x() << ',' << t.x.y() << ',' << t.x.z() << ',' << t.radius << '\n';
  }
  {
    auto f = open_out(dir + "/initial.csv");
    f << "x,y,z,radius,species,vx,vy,vz\n";
    const Particles& p = run.initial;
    for (std::size_t i = 0; i < p.size(); ++i)
      f << p.x[i].x() << ',' << p.x[i].y() << ',' << p.x[i].z() << ',' << p.radius[i] << ','
        << p.species[i] << ',' << p.v[i].x() << ',' << p.v[i].y() << ',' << p.v[i].z() << '\n';
  }
  open_out(dir + "/scene.json") << scene_to_json(scene).dump(2) << '\n';
  open_out(dir + "/summary.json") << summary_to_json(run.summary).dump(2) << '\n';
}

}  // namespace pipeflow
