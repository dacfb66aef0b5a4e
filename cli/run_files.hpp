// Files a run writes with `simulate --out DIR` and `--vtk-every N` (format in docs/output.md).
#pragma once
#include <string>

#include "sweep/scene_run.hpp"

namespace pipeflow {

/// timeseries.csv, density_s<k>.csv (one per species), texture.csv, initial.csv, scene.json,
/// summary.json in `dir` (created if missing).
void write_run_files(const std::string& dir, const Scene& scene, const RunOutcome& run);

/// Legacy-VTK polydata snapshot of the grains (ParaView: Glyph with scale by "radius").
void write_vtk_snapshot(const std::string& path, const Engine& e);
/// The texture spheres as a VTK polydata file.
void write_vtk_texture(const std::string& path, const std::vector<TextureSphere>& tex);

}  // namespace pipeflow
