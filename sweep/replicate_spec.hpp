// The "replicates" block of a campaign spec (docs/campaigns.md "Replicates"): which result's
// seed-to-seed error to bring below which target, with how many seeds at least and at most. Read
// and validated with the rest of the spec (sweep/spec.cpp calls read_replicates_block); the rule
// is sweep/replicates.hpp, the runs sweep/replicate_runs.hpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "sweep/replicates.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

/// The scene path the replicates vary: seed k of a point (k = 1..n) runs with
/// initial.seed = the base's seed + k - 1, so the base grid's run is seed 1.
inline constexpr const char* kSeedAxis = "initial.seed";
/// The most seeds a point may ask for.
inline constexpr long kMaxReplicates = 1000;

struct ReplicateSpec {
  std::string result;  ///< a numeric result a run stores
  replicates::Rule rule;
};

/// Reads and validates a "replicates" block (nullptr: none) against the campaign's axes (the seed
/// must not be one of them); every problem goes into issues, named replicates.<key> with its value.
std::optional<ReplicateSpec> read_replicates_block(const Json* block, const std::vector<Axis>& axes,
                                                   std::vector<InputIssue>& issues);

/// The replicates block of a validated campaign spec (nullopt: none).
std::optional<ReplicateSpec> replicates_of(const Json& spec);

}  // namespace pipeflow
