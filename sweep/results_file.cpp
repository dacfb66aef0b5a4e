#include "sweep/results_file.hpp"

#include <filesystem>

namespace pipeflow {

db::Store create_results(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  return db::Store::open(path, {.create = true});
}

std::shared_ptr<RunLock> lock_results(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  return std::make_shared<RunLock>(path);
}

}  // namespace pipeflow
