// A results file as the commands and the Python module name and open it: the default path of a
// campaign's file, the file created with its folder and its run lock (`run`, `shard`, `merge`,
// pipeflow.run), and which of its campaigns a name (or none) means.
#pragma once
#include <memory>
#include <string>

#include "db/store.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {

/// The results file of a campaign when none is named: results/<name>.sqlite.
std::string default_results_file(const std::string& campaign);
/// A results file for writing, created (with its folder) when missing.
db::Store create_results(const std::string& path);
/// The run lock of a results file (RunLock), its folder created first: one process at a time
/// registers, runs, resumes or merges into a file.
std::shared_ptr<RunLock> lock_results(const std::string& path);

/// The campaign `name` of the file (InputError naming `option` if it has none such). An empty
/// name means the file's only campaign (InputError if it holds several or none), or, with
/// `empty_means_all`, every campaign ("" is returned).
std::string resolve_campaign(const db::Reader& store, const std::string& name, const std::string& db_path,
                             bool empty_means_all = false, const std::string& option = "--campaign");

}  // namespace pipeflow
