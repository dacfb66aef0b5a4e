// VTK XML PolyData files (.vtp, binary, appended raw data) and their .pvd time collection: the
// formats ParaView opens. Only the encoding; what goes in a snapshot is sweep/snapshot_series.*.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace pipeflow::vtk {

/// One data array: `components` values per point (or cell), little-endian bytes of `type`
/// ("Float64", "Int32", "UInt32", "Int64").
struct Array {
  std::string name, type;
  int components = 1;
  std::string bytes;
};

template <class T>
Array array_of(const std::string& name, const std::string& type, int components, const std::vector<T>& v) {
  return {name, type, components,
          std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T))};
}

/// A polydata piece: points (x, y, z as Float64), arrays on the points, and either one vertex per
/// point (`vertices`) or polygons given by connectivity and end offsets (VTK's convention).
struct PolyData {
  std::vector<double> points;  ///< 3 per point [m]
  std::vector<Array> point_arrays;
  bool vertices = true;
  std::vector<std::int64_t> poly_connectivity, poly_offsets;
};

/// Writes `data` to `path` (through a temporary file and a rename: a reader or a killed run never
/// sees half a file). Throws std::runtime_error when it cannot.
void write_polydata(const std::string& path, const PolyData& data);

/// A .pvd collection entry: the simulated time [s] and the file (relative to the .pvd).
struct CollectionEntry {
  double time = 0;
  std::string file;
};
/// Writes the collection (atomically, as write_polydata); times with 17 significant digits.
void write_collection(const std::string& path, const std::vector<CollectionEntry>& entries);
/// The entries of a collection this module wrote (empty when the file does not exist).
std::vector<CollectionEntry> read_collection(const std::string& path);

}  // namespace pipeflow::vtk
