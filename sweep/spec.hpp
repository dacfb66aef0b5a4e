// Campaign specs: a base scene, grid axes (Cartesian product), optional zip blocks (lists that
// vary together) and exclusions; enumeration into runs with content-addressed run ids.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "engine/scene.hpp"

namespace pipeflow {

/// One grid axis (or one member of a zip block): a dotted scene path and its values.
struct Axis {
  std::string path;
  std::vector<Json> values;
  int zip_group = -1;  ///< -1: a product axis; else the index of its zip block
};

struct CampaignRun {
  std::string run_id;
  Scene scene;
  Json params;                                ///< canonical scene JSON (what the id hashes)
  std::vector<std::pair<std::string, Json>> grid_values;  ///< axis path -> value, in axis order
};

struct Campaign {
  std::string name;
  std::string description;
  Json spec;                 ///< the spec as given
  std::vector<Axis> axes;    ///< product axes first, then zip members
  std::vector<CampaignRun> runs;
  std::size_t excluded = 0;  ///< grid points removed by "exclude"
};

/// Largest number of runs a spec may describe (a bigger grid is almost surely a mistake).
inline constexpr std::size_t kMaxRuns = 100000;

/// Parses, validates (every run's physics included) and enumerates a campaign spec. Throws
/// InputError listing every problem, each naming its JSON path and value; nothing is run or written.
Campaign campaign_from_json(const Json& spec);
Campaign load_campaign(const std::string& path);

/// Version of the canonical parameter form; changing it changes every run id.
inline constexpr const char* kRunIdSchema = "pipeflow-run-v1";

/// The canonical text of a scene: all defaults filled in, keys sorted, numbers as the shortest
/// text that round-trips their double value (so 0.1, 0.10 and 1e-1 agree), a schema version.
std::string canonical_text(const Scene& scene);
/// Run id: the first 20 hex digits (80 bits) of SHA-256 over canonical_text.
std::string run_id(const Scene& scene);


}  // namespace pipeflow
