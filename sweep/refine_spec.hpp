// The "refine" block of a campaign spec (docs/campaigns.md "Refinement"): which two grid axes to
// refine, by which result, in how many rounds, with how many runs at most. Read and validated
// with the rest of the spec (sweep/spec.cpp calls read_refine_block); the rule is sweep/refine.hpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "sweep/spec.hpp"

namespace pipeflow {

struct RefineSpec {
  std::string x_axis, y_axis;  ///< two numeric product axes of "grid"
  std::string by;              ///< regime_name (categorical) or a scalar result (numeric)
  bool categorical = true;
  int rounds = 1;              ///< rounds after the base grid (>= 1)
  long max_runs = 1;           ///< refined runs in all rounds together (>= 1)
  double threshold = 0.1;      ///< numeric `by`: scaled change across a cell that splits it
};

/// The deepest refinement a spec may ask for: 2^rounds lattice steps per base cell must stay exact.
inline constexpr int kMaxRefineRounds = 20;

/// Reads and validates a "refine" block (nullptr: none) against the campaign's axes; every
/// problem goes into issues, named refine.<key> with its value.
std::optional<RefineSpec> read_refine_block(const Json* block, const std::vector<Axis>& axes,
                                            std::vector<InputIssue>& issues);

/// Whether `name` is a numeric result a run stores: the run summary's numbers and the derived
/// scalars (per-species names for up to 16 species). `regime` is a code, not a quantity.
bool is_numeric_result(const std::string& name);

/// The refine block of a validated campaign (nullopt: it has none).
std::optional<RefineSpec> refine_of(const Campaign& c);

}  // namespace pipeflow
