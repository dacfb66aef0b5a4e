// libFuzzer target: arbitrary bytes through the scene and campaign parsers and validators.
//
// Every input is parsed as JSON (pipeflow::parse_json_text), then read as a scene
// (scene_from_json) and as a campaign spec (campaign_from_json). pipeflow::InputError is the
// expected answer to bad input and is caught; anything else (another exception, a crash, an
// AddressSanitizer or UndefinedBehaviorSanitizer report) is a finding.
//
// Two more properties are checked, since run ids depend on them:
//  - a scene that validates re-reads from its fully defaulted form (scene_to_json) as the same
//    scene (same canonical text), and
//  - a campaign's runs all have distinct ids and valid scenes.
//
// Large grids: campaign_from_json enumerates and validates every run (up to 100,000, about 3 s and
// 400 MB in a Release build, several times that under the sanitizers). A few hundred bytes of
// JSON can describe that many (5 axes of 10 values), so inputs whose grid would have more than
// PIPEFLOW_FUZZ_MAX_RUNS runs (default 2000) but at most 100,000 are not given to
// campaign_from_json; grids above 100,000 are (they are refused before enumeration).
// Build: cmake -DPIPEFLOW_FUZZ=ON with clang (scripts/fuzz.sh does everything).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "engine/scene.hpp"
#include "sweep/spec.hpp"

namespace {

using pipeflow::Json;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "spec_fuzzer: property violated: %s\n", what.c_str());
  std::abort();
}

std::size_t max_runs() {
  static const std::size_t n = [] {
    const char* e = std::getenv("PIPEFLOW_FUZZ_MAX_RUNS");
    return e ? static_cast<std::size_t>(std::strtoull(e, nullptr, 10)) : std::size_t{2000};
  }();
  return n;
}

/// Upper bound of the number of grid points campaign_from_json would enumerate (it refuses
/// malformed axes before enumerating, so only well-formed ones need counting).
double grid_points(const Json& doc) {
  if (!doc.is_object()) return 1;
  double n = 1;
  if (auto g = doc.find("grid"); g != doc.end() && g->is_object())
    for (const auto& axis : *g)
      if (axis.is_array()) n *= static_cast<double>(axis.size());
  auto block = [&n](const Json& z) {
    if (!z.is_object()) return;
    std::size_t longest = 0;
    for (const auto& axis : z)
      if (axis.is_array() && axis.size() > longest) longest = axis.size();
    if (longest > 0) n *= static_cast<double>(longest);
  };
  if (auto z = doc.find("zip"); z != doc.end()) {
    if (z->is_array())
      for (const auto& b : *z) block(b);
    else
      block(*z);
  }
  return n;
}

void fuzz_scene(const Json& doc) {
  pipeflow::Scene s;
  try {
    s = pipeflow::scene_from_json(doc);
  } catch (const pipeflow::InputError&) {
    return;
  }
  // Accepted: the derived quantities must be computable, and the canonical form must re-read.
  (void)s.grain_counts();
  (void)s.rayleigh_time();
  (void)s.total_steps();
  (void)s.sample_every_steps();
  const std::string canonical = pipeflow::canonical_text(s);
  try {
    const pipeflow::Scene again = pipeflow::scene_from_json(pipeflow::scene_to_json(s));
    if (pipeflow::canonical_text(again) != canonical)
      finding("scene_to_json does not re-read as the same scene:\n" + canonical + "\n" +
              pipeflow::canonical_text(again));
  } catch (const pipeflow::InputError& e) {
    finding(std::string("a valid scene's scene_to_json form is refused: ") + e.what() + "\n" + canonical);
  }
}

void fuzz_campaign(const Json& doc) {
  const double points = grid_points(doc);
  if (points > static_cast<double>(max_runs()) && points <= static_cast<double>(pipeflow::kMaxRuns)) return;
  try {
    const pipeflow::Campaign c = pipeflow::campaign_from_json(doc);
    if (c.runs.empty()) finding("campaign_from_json accepted a campaign without runs");
    std::set<std::string> ids;
    for (const auto& r : c.runs) {
      if (!ids.insert(r.run_id).second) finding("two runs of one campaign share the id " + r.run_id);
      if (r.run_id != pipeflow::run_id(r.scene)) finding("a run's id is not the id of its scene");
    }
  } catch (const pipeflow::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Json doc;
  try {
    doc = pipeflow::parse_json_text(text, "input");
  } catch (const pipeflow::InputError&) {
    return 0;
  }
  fuzz_scene(doc);
  fuzz_campaign(doc);
  return 0;
}
