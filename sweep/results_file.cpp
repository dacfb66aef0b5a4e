#include "sweep/results_file.hpp"

#include <algorithm>
#include <filesystem>

#include "engine/scene_error.hpp"

namespace pipeflow {

std::string default_results_file(const std::string& campaign) { return "results/" + campaign + ".sqlite"; }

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

std::string resolve_campaign(const db::Reader& store, const std::string& name, const std::string& db_path,
                             bool empty_means_all, const std::string& option) {
  const auto names = store.campaigns();
  if (name.empty()) {
    if (empty_means_all) return "";
    if (names.size() != 1)
      throw InputError({{option, "", "the database holds " + std::to_string(names.size()) + " campaigns; name one with " +
                                         option}});
    return names[0];
  }
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw InputError({{option, name, "no such campaign in " + db_path}});
  return name;
}

}  // namespace pipeflow
