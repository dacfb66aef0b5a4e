// A run's ParaView time series (docs/output.md "Snapshots"): one VTK XML file of the grains per
// snapshot, named by simulated time, the .pvd collection that carries the times, and the wall
// cylinder and the texture spheres as files of their own. Snapshots only read the engine's state.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "sweep/vtk_xml.hpp"

namespace pipeflow {

/// Where a campaign run's snapshots go: beside the results file, never inside it,
/// <db without extension>.vtk/<run_id>/ (results/a.sqlite -> results/a.vtk/<run_id>/).
std::string snapshot_dir(const std::string& db_path, const std::string& run_id);

class SnapshotSeries {
 public:
  /// The series in `dir` (created), a snapshot every `every` steps; the entries of an earlier
  /// session (grains.pvd) are read back so that a resumed run continues the same collection.
  SnapshotSeries(std::string dir, std::int64_t every);
  /// A run resumed at time t [s]: entries after t were written after its checkpoint and will be
  /// written again, so they leave the collection (no duplicates, no gaps).
  void resume_at(double t);
  /// Steps from `step` to the next snapshot (>= 1).
  std::int64_t steps_to_next(std::int64_t step) const { return every_ - step % every_; }
  /// Writes the snapshot of the engine's state when its step is a multiple of `every` (an entry
  /// of the same time is replaced); the wall and the texture with the first one.
  void maybe_write(const Engine& e);
  const std::vector<vtk::CollectionEntry>& entries() const { return entries_; }

 private:
  void write_geometry(const Engine& e) const;
  std::string dir_;
  std::int64_t every_;
  std::vector<vtk::CollectionEntry> entries_;
  bool geometry_written_ = false;
};

/// The file name of the snapshot at time t [s]: grains_t<seconds, 9 decimals>.vtp.
std::string snapshot_file_name(double t);

}  // namespace pipeflow
