// Opening a results file to run a campaign into it, as `run`, `shard`, `merge` and the Python
// module's run() do: its folder created, its run lock taken.
#pragma once
#include <memory>
#include <string>

#include "db/store.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {

/// A results file for writing, created (with its folder) when missing.
db::Store create_results(const std::string& path);
/// The run lock of a results file (RunLock), its folder created first: one process at a time
/// registers, runs, resumes or merges into a file.
std::shared_ptr<RunLock> lock_results(const std::string& path);

}  // namespace pipeflow
