#include "sweep/vtk_xml.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pipeflow::vtk {

namespace {

/// Writes `text` to `path` through `path.tmp` and a rename.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

/// Appended data: every block is its byte count (UInt64, the header_type) then its bytes; the
/// XML names each block by its offset from the start of the data.
class Appended {
 public:
  std::string reference(const Array& a) {
    std::ostringstream x;
    x << "<DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
      << "\" format=\"appended\" offset=\"" << data_.size() << "\"/>\n";
    const std::uint64_t n = a.bytes.size();
    data_.append(reinterpret_cast<const char*>(&n), sizeof n);
    data_ += a.bytes;
    return x.str();
  }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

std::string number(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", t);
  return buf;
}

}  // namespace

void write_polydata(const std::string& path, const PolyData& d) {
  static_assert(sizeof(double) == 8 && sizeof(std::int64_t) == 8);
  const std::size_t n = d.points.size() / 3;
  Appended app;
  std::ostringstream x;
  // VTK reads the raw blocks in the byte order declared here; pipeflow runs on little-endian
  // machines only (the results file's blobs are little-endian too).
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\">\n<PolyData>\n";
  const std::size_t polys = d.vertices ? 0 : d.poly_offsets.size();
  x << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << (d.vertices ? n : 0)
    << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << polys << "\">\n<PointData>\n";
  for (const Array& a : d.point_arrays) x << app.reference(a);
  x << "</PointData>\n<Points>\n" << app.reference(array_of("points", "Float64", 3, d.points)) << "</Points>\n";
  std::vector<std::int64_t> connectivity = d.poly_connectivity, offsets = d.poly_offsets;
  if (d.vertices) {
    connectivity.resize(n);
    offsets.resize(n);
    for (std::size_t i = 0; i < n; ++i) connectivity[i] = static_cast<std::int64_t>(i), offsets[i] = static_cast<std::int64_t>(i + 1);
  }
  x << (d.vertices ? "<Verts>\n" : "<Polys>\n") << app.reference(array_of("connectivity", "Int64", 1, connectivity))
    << app.reference(array_of("offsets", "Int64", 1, offsets)) << (d.vertices ? "</Verts>\n" : "</Polys>\n");
  x << "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_" << app.data() << "\n</AppendedData>\n</VTKFile>\n";
  write_atomically(path, x.str());
}

void write_collection(const std::string& path, const std::vector<CollectionEntry>& entries) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       "<Collection>\n";
  for (const auto& e : entries)
    x << "<DataSet timestep=\"" << number(e.time) << "\" group=\"\" part=\"0\" file=\"" << e.file << "\"/>\n";
  x << "</Collection>\n</VTKFile>\n";
  write_atomically(path, x.str());
}

std::vector<CollectionEntry> read_collection(const std::string& path) {
  std::vector<CollectionEntry> out;
  std::ifstream f(path);
  std::string line;
  // One DataSet per line, as write_collection writes them.
  auto attribute = [](const std::string& l, const std::string& key) {
    const auto a = l.find(key + "=\"");
    if (a == std::string::npos) return std::string();
    const auto b = l.find('"', a + key.size() + 2);
    return l.substr(a + key.size() + 2, b - a - key.size() - 2);
  };
  while (std::getline(f, line)) {
    if (line.find("<DataSet ") == std::string::npos) continue;
    out.push_back({std::stod(attribute(line, "timestep")), attribute(line, "file")});
  }
  return out;
}

}  // namespace pipeflow::vtk
