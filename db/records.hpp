// What goes into and comes out of the results file, as plain values: run states, a run's row,
// its results (scalars, series, maps), checkpoints, state counts and query tables. No SQL here;
// db/reader.hpp and db/store.hpp read and write these.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace pipeflow::db {

/// Run states. A run is `done` only together with its results (one transaction).
inline constexpr const char* kPending = "pending";
inline constexpr const char* kRunning = "running";
inline constexpr const char* kDone = "done";
inline constexpr const char* kFailed = "failed";

struct RunInfo {
  std::string run_id;
  std::string state;
  std::string params_json;      ///< canonical parameters (the full scene) as JSON
  int attempts = 0;             ///< attempts that were not interrupted (see Store::claim)
  std::string error;            ///< last error text ("" if none)
  std::string stop_reason;      ///< why a done run stopped: "duration", "converged", "jammed"
  double progress = 0;          ///< fraction of the run's steps done (running runs)
  double wall_seconds = 0;
  std::string engine_version;
  std::string started_at, finished_at;  ///< ISO 8601 UTC or ""
};

/// One named column of a time series (all columns of a run have the same length).
struct SeriesColumn {
  std::string name;
  std::vector<double> values;
};

/// A space-time map: rows x cols float32 values, row-major, with the axes' origins and steps.
struct SpaceTimeMap {
  std::string name;             ///< e.g. "density_s0"
  int rows = 0, cols = 0;       ///< rows = samples in time, cols = bins along z
  double t0 = 0, dt = 0;        ///< time of row 0 and row spacing [s]
  double z0 = 0, dz = 0;        ///< centre of column 0 and column spacing [m]
  std::vector<float> data;
};

struct RunResults {
  std::map<std::string, double> scalars;  ///< e.g. mass_flux_mean, mass_flux_stderr
  std::vector<SeriesColumn> series;
  std::vector<SpaceTimeMap> maps;
  std::string stop_reason;
  double wall_seconds = 0;
  std::string engine_version;
};

struct Checkpoint {
  std::int64_t step = 0;
  std::vector<std::uint8_t> blob;
};

struct StateCounts {
  std::string campaign;
  std::int64_t pending = 0, running = 0, done = 0, failed = 0;
};

/// The runs of a campaign at one integer value (level) of a grid axis, and how many are done.
struct LevelCounts {
  std::int64_t level = 0;
  std::int64_t runs = 0, done = 0;
  bool operator==(const LevelCounts&) const = default;
};

/// Result of an arbitrary read-only query: column names and rows of values.
using Value = std::variant<std::nullptr_t, std::int64_t, double, std::string>;
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Value>> rows;
};

}  // namespace pipeflow::db
