#include "cli/common.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "engine/json_reader.hpp"
#include "engine/scene_error.hpp"

namespace pipeflow {

namespace {
void require_file(const std::string& path, const std::string& option) {
  if (!std::filesystem::exists(path)) throw InputError({{option, path, "no such results database"}});
}
}  // namespace

db::Reader open_results_to_read(const std::string& path, const std::string& option, bool snapshot) {
  require_file(path, option);
  return db::Reader::open(path, snapshot);
}

db::Store open_results_to_write(const std::string& path, const std::string& option) {
  require_file(path, option);
  return db::Store::open(path);
}

void write_output_file(const std::string& option, const std::string& path, const std::string& text) {
  try {
    write_text_file(path, text);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what(), prefix = "cannot write " + path + ": ";
    throw InputError({{option, path, "cannot write this file: " + (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what)}});
  }
}

StoredRun load_done_run(const db::Reader& store, const std::string& id, const std::string& db_path, bool with_maps,
                        const std::string& option) {
  auto info = store.run(id);
  if (!info) throw InputError({{option, id, "no such run in " + db_path}});
  if (info->state != db::kDone) throw InputError({{option, id, "run is " + info->state + ", not done"}});
  Scene scene = scene_from_json(parse_json_text(info->params_json, "run " + id));
  return StoredRun{*info, std::move(scene), store.scalars(id), with_maps ? store.maps(id) : std::vector<db::SpaceTimeMap>{}};
}

int finish_report(const SchedulerReport& r, const std::string& db_path) {
  std::fprintf(stderr, "pipeflow: this session: %ld done, %ld failed, %ld interrupted (checkpointed)", r.done, r.failed,
               r.interrupted);
  if (r.unsaved > 0) std::fprintf(stderr, ", %ld not saved (results file error)", r.unsaved);
  std::fprintf(stderr, "; database %s\n", db_path.c_str());
  if (r.interrupted > 0 || r.unsaved > 0)
    std::fprintf(stderr, "pipeflow: continue with: pipeflow resume --db %s\n", db_path.c_str());
  if (r.failed > 0 || r.unsaved > 0) return kExitFailed;
  if (r.interrupted > 0 || stop_requested()) return kExitInterrupted;
  return 0;
}

}  // namespace pipeflow
