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

void write_vtk_snapshot(const std::string& path, const Engine& e) {
  const Particles& p = e.particles();
  auto f = open_out(path);
  f.precision(9);
  f << "# vtk DataFile Version 3.0\npipeflow grains t=" << e.time() << " s\nASCII\nDATASET POLYDATA\n";
  f << "POINTS " << p.size() << " double\n";
  for (std::size_t i = 0; i < p.size(); ++i) f << p.x[i].x() << ' ' << p.x[i].y() << ' ' << p.x[i].z() << '\n';
  f << "VERTICES " << p.size() << ' ' << 2 * p.size() << '\n';
  for (std::size_t i = 0; i < p.size(); ++i) f << "1 " << i << '\n';
  f << "POINT_DATA " << p.size() << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (double r : p.radius) f << r << '\n';
  f << "SCALARS species int 1\nLOOKUP_TABLE default\n";
  for (auto s : p.species) f << s << '\n';
  f << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (auto i : p.id) f << i << '\n';
  f << "VECTORS velocity double\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 v = e.velocity(i);
    f << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  }
  f << "VECTORS angular_velocity double\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 w = e.angular_velocity(i);
    f << w.x() << ' ' << w.y() << ' ' << w.z() << '\n';
  }
}

void write_vtk_texture(const std::string& path, const std::vector<TextureSphere>& tex) {
  auto f = open_out(path);
  f << "# vtk DataFile Version 3.0\npipeflow texture spheres\nASCII\nDATASET POLYDATA\n";
  f << "POINTS " << tex.size() << " double\n";
  for (const auto& t : tex) f << t.x.x() << ' ' << t.x.y() << ' ' << t.x.z() << '\n';
  f << "VERTICES " << tex.size() << ' ' << 2 * tex.size() << '\n';
  for (std::size_t i = 0; i < tex.size(); ++i) f << "1 " << i << '\n';
  f << "POINT_DATA " << tex.size() << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (const auto& t : tex) f << t.radius << '\n';
}

}  // namespace pipeflow
