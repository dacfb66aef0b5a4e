#include "sweep/replicate_spec.hpp"

#include <algorithm>

#include "sweep/refine_spec.hpp"  // is_numeric_result

namespace pipeflow {

std::optional<ReplicateSpec> read_replicates_block(const Json* block, const std::vector<Axis>& axes,
                                                   std::vector<InputIssue>& issues) {
  if (!block) return std::nullopt;
  const std::size_t before = issues.size();
  ObjectReader r(block, "replicates", issues);
  if (!block->is_object()) return std::nullopt;
  ReplicateSpec s;

  if (!r.has("result")) {
    r.issue("result", "required: the numeric result whose seed-to-seed error to bound, e.g. mass_flux_mean");
  } else {
    s.result = r.string("result", "");
    if (r.raw("result")->is_string() && !is_numeric_result(s.result))
      r.issue("result", "not a numeric result a run stores, e.g. mass_flux_mean (docs/analysis.md lists them)");
  }

  if (!r.has("stderr_rel")) {
    r.issue("stderr_rel", "required: the target of the seed-to-seed standard error over |mean|, e.g. 0.01");
  } else {
    s.rule.stderr_rel = r.number("stderr_rel", 0.01);
    if (!(s.rule.stderr_rel > 0 && s.rule.stderr_rel < 1))
      r.issue("stderr_rel", "must lie in (0, 1): the standard error as a fraction of |mean|");
  }

  long min = 2, max = 8;
  if (!r.has("min")) {
    r.issue("min", "required: the seeds every grid point gets (at least 2: an error needs two)");
  } else {
    min = static_cast<long>(std::clamp<std::int64_t>(r.integer("min", 2), -1, kMaxReplicates + 1));
    if (min < 2 || min > kMaxReplicates)
      r.issue("min", "must lie in [2, " + std::to_string(kMaxReplicates) + "]: a seed-to-seed error needs two seeds");
  }
  if (!r.has("max")) {
    r.issue("max", "required: the most seeds a grid point gets");
  } else {
    max = static_cast<long>(std::clamp<std::int64_t>(r.integer("max", 8), -1, kMaxReplicates + 1));
    if (max > kMaxReplicates) r.issue("max", "must be <= " + std::to_string(kMaxReplicates));
    else if (max < min) r.issue("max", "must be >= min (" + std::to_string(min) + ")");
  }
  s.rule.min = static_cast<std::size_t>(std::max(min, 2L));
  s.rule.max = static_cast<std::size_t>(std::max(max, min));

  for (const auto& a : axes)
    if (a.path == kSeedAxis)
      issues.push_back({"replicates", "", std::string("the replicates vary ") + kSeedAxis + ", which is also an axis of \"" +
                                              (a.zip_group >= 0 ? "zip" : "grid") + "\": remove one of them"});
  r.finish();
  if (issues.size() != before) return std::nullopt;
  return s;
}

std::optional<ReplicateSpec> replicates_of(const Json& spec) {
  if (!spec.is_object() || !spec.contains("replicates")) return std::nullopt;
  std::vector<InputIssue> issues;
  auto s = read_replicates_block(&spec["replicates"], {}, issues);
  if (!issues.empty()) throw InputError(std::move(issues));
  return s;
}

}  // namespace pipeflow
