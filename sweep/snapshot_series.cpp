#include "sweep/snapshot_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <numeric>

namespace pipeflow {

namespace {
constexpr const char* kCollection = "grains.pvd";
/// Facets around the wall cylinder: the polygon's inner radius R cos(pi / 48) differs from R by
/// 1 - cos(pi / 48) = 0.2 %, below a grain's size relative to the pipe in every scene.
constexpr int kWallFacets = 48;

vtk::Array vectors(const char* name, std::size_t n, const std::vector<std::size_t>& order,
                   const std::function<Vec3(std::size_t)>& at) {
  std::vector<double> v(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 x = at(order[k]);
    v[3 * k] = x.x(), v[3 * k + 1] = x.y(), v[3 * k + 2] = x.z();
  }
  return vtk::array_of(name, "Float64", 3, v);
}

/// The cylinder r = R over z in [0, L) as quadrilaterals (normals pointing inwards do not matter
/// to ParaView's rendering).
vtk::PolyData wall_of(const Scene& s) {
  vtk::PolyData d;
  d.vertices = false;
  const double r = s.pipe_radius(), l = s.pipe.length;
  for (int ring = 0; ring < 2; ++ring)
    for (int k = 0; k < kWallFacets; ++k) {
      const double a = 2 * M_PI * k / kWallFacets;
      d.points.insert(d.points.end(), {r * std::cos(a), r * std::sin(a), ring * l});
    }
  for (int k = 0; k < kWallFacets; ++k) {
    const std::int64_t k1 = (k + 1) % kWallFacets;
    d.poly_connectivity.insert(d.poly_connectivity.end(), {k, k1, kWallFacets + k1, kWallFacets + k});
    d.poly_offsets.push_back(4 * (k + 1));
  }
  return d;
}
}  // namespace

std::string snapshot_dir(const std::string& db_path, const std::string& run_id) {
  std::filesystem::path p(db_path);
  p.replace_extension(".vtk");
  return (p / run_id).string();
}

std::string snapshot_file_name(double t) {
  char name[64];
  std::snprintf(name, sizeof name, "grains_t%014.9f.vtp", t);
  return name;
}

SnapshotSeries::SnapshotSeries(std::string dir, std::int64_t every) : dir_(std::move(dir)), every_(every) {
  std::filesystem::create_directories(dir_);
  entries_ = vtk::read_collection(dir_ + "/" + kCollection);
}

void SnapshotSeries::resume_at(double t) {
  std::erase_if(entries_, [t](const vtk::CollectionEntry& e) { return e.time > t; });
}

void SnapshotSeries::write_geometry(const Engine& e) const {
  vtk::write_polydata(dir_ + "/wall.vtp", wall_of(e.scene()));
  vtk::PolyData tex;
  std::vector<double> radius;
  for (const TextureSphere& t : e.texture()) {
    tex.points.insert(tex.points.end(), {t.x.x(), t.x.y(), t.x.z()});
    radius.push_back(t.radius);
  }
  tex.point_arrays.push_back(vtk::array_of("radius", "Float64", 1, radius));
  vtk::write_polydata(dir_ + "/texture.vtp", tex);
}

void SnapshotSeries::maybe_write(const Engine& e) {
  if (e.step_count() % every_ != 0) return;
  if (!geometry_written_) write_geometry(e);
  geometry_written_ = true;
  const Particles& p = e.particles();
  const std::size_t n = p.size();
  // Grains in id order, so that point k is the same grain in every snapshot (slots are reordered).
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&p](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  const std::vector<std::uint32_t> contacts = e.contact_counts();
  vtk::PolyData d;
  d.points.resize(3 * n);
  std::vector<double> radius(n);
  std::vector<std::int32_t> species(n), id(n), count(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    d.points[3 * k] = p.x[i].x(), d.points[3 * k + 1] = p.x[i].y(), d.points[3 * k + 2] = p.x[i].z();
    radius[k] = p.radius[i];
    species[k] = p.species[i];
    id[k] = static_cast<std::int32_t>(p.id[i]);
    count[k] = static_cast<std::int32_t>(contacts[i]);
  }
  d.point_arrays = {vtk::array_of("radius", "Float64", 1, radius), vtk::array_of("species", "Int32", 1, species),
                    vtk::array_of("id", "Int32", 1, id),
                    vectors("velocity", n, order, [&e](std::size_t i) { return e.velocity(i); }),
                    vectors("angular_velocity", n, order, [&e](std::size_t i) { return e.angular_velocity(i); }),
                    vtk::array_of("contact_count", "Int32", 1, count)};
  const double t = e.time();
  const std::string file = snapshot_file_name(t);
  vtk::write_polydata(dir_ + "/" + file, d);
  std::erase_if(entries_, [t](const vtk::CollectionEntry& x) { return x.time == t; });
  entries_.push_back({t, file});
  std::sort(entries_.begin(), entries_.end(),
            [](const vtk::CollectionEntry& a, const vtk::CollectionEntry& b) { return a.time < b.time; });
  vtk::write_collection(dir_ + "/" + kCollection, entries_);
}

}  // namespace pipeflow
