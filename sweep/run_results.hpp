// What the store keeps of a finished run: scalars, time series and space-time maps, with the
// derived results of docs/analysis.md. The local scheduler and the MPI workers store exactly these.
#pragma once
#include "db/store.hpp"

namespace pipeflow {

class SceneRunner;
struct Scene;

/// Version string stored with every run: "pipeflow " + the CMake project version.
extern const char* const kEngineVersion;

/// The results stored for a finished run (scalars, series, maps, derived scalars).
db::RunResults results_of(const SceneRunner& runner, const Scene& scene);

}  // namespace pipeflow
