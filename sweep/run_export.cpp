#include "sweep/run_export.hpp"

#include <filesystem>
#include <sstream>

#include "engine/json_reader.hpp"
#include "sweep/text_file.hpp"

namespace pipeflow {

namespace {

std::string series_csv(const std::vector<db::SeriesColumn>& series) {
  std::ostringstream f;
  f.precision(17);
  for (std::size_t c = 0; c < series.size(); ++c) f << (c ? "," : "") << csv_cell(series[c].name);
  f << "\n";
  const std::size_t rows = series.empty() ? 0 : series[0].values.size();
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < series.size(); ++c) f << (c ? "," : "") << series[c].values[r];
    f << "\n";
  }
  return f.str();
}

std::string map_csv(const db::SpaceTimeMap& m) {
  std::ostringstream f;
  f.precision(7);  // the map holds float32 values
  f << "time";
  // Axial maps (density_s<k>) are binned in z [m]; radial ones (radial_s<k>) in rho^2 [m^2].
  const char* axis = m.name.rfind("radial_", 0) == 0 ? ",rho2=" : ",z=";
  for (int b = 0; b < m.cols; ++b) f << axis << m.z0 + b * m.dz;
  f << "\n";
  const auto cols = static_cast<std::size_t>(m.cols);
  for (int r = 0; r < m.rows; ++r) {
    f << m.t0 + r * m.dt;
    for (std::size_t b = 0; b < cols; ++b) f << "," << m.data[static_cast<std::size_t>(r) * cols + b];
    f << "\n";
  }
  return f.str();
}

}  // namespace

void export_run(const std::string& dir, const std::string& params_json, const std::map<std::string, double>& scalars,
                const std::vector<db::SeriesColumn>& series, const std::vector<db::SpaceTimeMap>& maps) {
  std::filesystem::create_directories(dir);
  write_text_file(dir + "/timeseries.csv", series_csv(series));
  for (const auto& m : maps) write_text_file(dir + "/" + m.name + ".csv", map_csv(m));
  write_text_file(dir + "/scene.json", parse_json_text(params_json, "run").dump(2) + "\n");
  Json results = Json::object();
  for (const auto& [k, v] : scalars) results[k] = v;
  write_text_file(dir + "/results.json", results.dump(2) + "\n");
}

}  // namespace pipeflow
