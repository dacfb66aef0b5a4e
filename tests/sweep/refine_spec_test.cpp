// The refine block of a spec (sweep/refine_spec.hpp) and a refined campaign's runs replayed from
// synthetic outcomes (sweep/refine_runs.hpp): midpoints, rounds, budget, refine_round, and the
// same points however often the replay is repeated or resumed.
#include <gtest/gtest.h>

#include <map>

#include "sweep/refine_runs.hpp"
#include "sweep/refine_spec.hpp"

using namespace pipeflow;

namespace {

std::vector<Axis> axes() {
  return {{"volume_fraction", {0.1, 0.2, 0.3}, -1},
          {"pipe.aspect_ratio", {4, 5}, -1},
          {"pipe.texture", {Json{{"kind", "none"}}}, -1},
          {"initial.seed", {1, 2}, 0},
          {"pipe.length", {0.1}, -1}};
}

std::vector<InputIssue> issues_of(const std::string& block) {
  std::vector<InputIssue> issues;
  const Json j = Json::parse(block);
  read_refine_block(&j, axes(), issues);
  return issues;
}

bool has(const std::vector<InputIssue>& v, const std::string& path, const std::string& fragment) {
  for (const auto& i : v)
    if (i.path == path && i.text().find(fragment) != std::string::npos) return true;
  return false;
}

const char* kGood = R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 3, "max_runs": 60})";

}  // namespace

TEST(RefineSpec, ReadsAGoodBlock) {
  std::vector<InputIssue> issues;
  const Json j = Json::parse(kGood);
  const auto s = read_refine_block(&j, axes(), issues);
  ASSERT_TRUE(issues.empty()) << issues[0].text();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->x_axis, "volume_fraction");
  EXPECT_EQ(s->y_axis, "pipe.aspect_ratio");
  EXPECT_TRUE(s->categorical);
  EXPECT_EQ(s->rounds, 3);
  EXPECT_EQ(s->max_runs, 60);
  const Json n = Json::parse(R"({"axes": ["pipe.aspect_ratio", "volume_fraction"], "by": "mass_flux_mean",
                                 "rounds": 1, "max_runs": 5, "threshold": 0.2})");
  const auto m = read_refine_block(&n, axes(), issues);
  ASSERT_TRUE(m && issues.empty());
  EXPECT_FALSE(m->categorical);
  EXPECT_DOUBLE_EQ(m->threshold, 0.2);
}

TEST(RefineSpec, EachProblemNamesItsField) {
  EXPECT_TRUE(has(issues_of("5"), "refine", "must be a JSON object"));
  EXPECT_TRUE(has(issues_of(R"({"by": "regime_name", "rounds": 1, "max_runs": 1})"), "refine.axes", "required"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction"], "by": "regime_name", "rounds": 1, "max_runs": 1})"),
                  "refine.axes", "exactly two"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.diameter"], "by": "regime_name", "rounds": 1, "max_runs": 1})"),
                  "refine.axes[1]", "\"pipe.diameter\": not an axis of \"grid\""));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.texture"], "by": "regime_name", "rounds": 1, "max_runs": 1})"),
                  "refine.axes[1]", "not a numeric axis"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["initial.seed", "volume_fraction"], "by": "regime_name", "rounds": 1, "max_runs": 1})"),
                  "refine.axes[0]", "zip axis"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.length"], "by": "regime_name", "rounds": 1, "max_runs": 1})"),
                  "refine.axes[1]", "two distinct values"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "volume_fraction"], "by": "regime_name", "rounds": 1, "max_runs": 1})"),
                  "refine.axes[1]", "same axis"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "flux", "rounds": 1, "max_runs": 1})"),
                  "refine.by", "refine.by = \"flux\": not a result"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime", "rounds": 1, "max_runs": 1})"),
                  "refine.by", "regime_name"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 0, "max_runs": 1})"),
                  "refine.rounds", "refine.rounds = 0: must lie in [1, 20]"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 1.5, "max_runs": 1})"),
                  "refine.rounds", "must be an integer"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 1, "max_runs": 0})"),
                  "refine.max_runs", "refine.max_runs = 0: must lie in [1, 100000]"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 1})"),
                  "refine.max_runs", "required"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 1, "max_runs": 1, "threshold": 0.2})"),
                  "refine.threshold", "only for a numeric"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "mass_flux_mean", "rounds": 1, "max_runs": 1, "threshold": 2})"),
                  "refine.threshold", "must lie in (0, 1)"));
  EXPECT_TRUE(has(issues_of(R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 1, "max_runs": 1, "round": 2})"),
                  "refine.round", "unknown key"));
}

namespace {

/// A campaign of 4 x 3 points in two texture slices, refined by a synthetic regime that changes
/// at volume_fraction 0.23 (plain pipe) or 0.33 (rings).
struct Synthetic {
  Campaign c;
  RefineSpec s;
  std::map<std::string, refine::Sample> outcomes;  ///< what the "runs" found so far

  explicit Synthetic(long max_runs = 60, int rounds = 2) {
    c = campaign_from_json(Json::parse(R"({"name": "r", "base": {"pipe": {"length": 0.05}},
      "grid": {"volume_fraction": [0.1, 0.2, 0.3, 0.4], "pipe.aspect_ratio": [4, 5, 6],
               "pipe.texture": [{"kind": "none"}, {"kind": "rings", "pitch": 0.01}]}})"));
    s = RefineSpec{"volume_fraction", "pipe.aspect_ratio", "regime_name", true, rounds, max_runs, 0.1};
  }
  static refine::Sample truth(const CampaignRun& r) {
    double phi = 0;
    bool rings = false;
    for (const auto& [p, v] : r.grid_values) {
      if (p == "volume_fraction") phi = v.get<double>();
      if (p == "pipe.texture") rings = v["kind"] == "rings";
    }
    return {true, phi > (rings ? 0.33 : 0.23) ? "jammed" : "steady", 0};
  }
  RefineOutcome outcome() const {
    return [this](const std::string& id) -> std::optional<refine::Sample> {
      auto it = outcomes.find(id);
      if (it == outcomes.end()) return std::nullopt;
      return it->second;
    };
  }
  /// The session loop without a simulation: "run" every run the plan has, replan, until complete.
  RefinementPlan run_all() {
    for (;;) {
      const RefinementPlan plan = plan_refinement(c, s, outcome());
      bool ran = false;
      for (const auto& r : plan.runs)
        if (!outcomes.count(r.run.run_id)) {
          outcomes[r.run.run_id] = truth(r.run);
          ran = true;
        }
      if (!ran && plan.complete) return plan;
    }
  }
};

double value(const RefinedRun& r, const std::string& path) {
  for (const auto& [p, v] : r.run.grid_values)
    if (p == path) return v.get<double>();
  return NAN;
}

}  // namespace

TEST(RefineRuns, RoundsAddMidpointsWhereTheRegimeChanges) {
  Synthetic t;
  const RefinementPlan plan = t.run_all();
  EXPECT_EQ(plan.rounds_planned, 2);
  ASSERT_GT(plan.runs.size(), t.c.runs.size());
  for (std::size_t k = 0; k < plan.runs.size(); ++k) {
    const auto& r = plan.runs[k];
    EXPECT_EQ(value(r, kRefineRoundAxis), k < t.c.runs.size() ? 0 : r.round);
    if (r.round == 0) continue;
    // Refined runs are ordinary runs: their scene holds the grid values, their id is canonical.
    EXPECT_EQ(r.run.run_id, run_id(r.run.scene));
    EXPECT_DOUBLE_EQ(r.run.scene.volume_fraction, value(r, "volume_fraction"));
    const double phi = value(r, "volume_fraction");
    const bool rings = r.run.scene.pipe.texture.kind != TextureKind::None;
    // Round 1 points lie in the base cell the boundary crosses, round 2 in its half.
    const double lo = rings ? 0.3 : 0.2, half = r.round == 1 ? 0.1 : 0.05;
    EXPECT_GE(phi, lo - 1e-12) << r.round;
    EXPECT_LE(phi, lo + 0.1 + 1e-12) << r.round;
    if (r.round == 2) {
      EXPECT_LE(std::fabs(phi - (rings ? 0.33 : 0.23)), half + 1e-12);
    }
  }
}

TEST(RefineRuns, ReplayAndResumeGiveTheSamePoints) {
  Synthetic a, b;
  const RefinementPlan pa = a.run_all();
  // Resumed: with every outcome known at once, one replay reaches the same plan.
  const RefinementPlan pb = plan_refinement(b.c, b.s, a.outcome());
  ASSERT_EQ(pa.runs.size(), pb.runs.size());
  for (std::size_t k = 0; k < pa.runs.size(); ++k) {
    EXPECT_EQ(pa.runs[k].run.run_id, pb.runs[k].run.run_id);
    EXPECT_EQ(pa.runs[k].round, pb.runs[k].round);
  }
  // Before any result, only the base grid is known and round 1 is not decided.
  const RefinementPlan p0 = plan_refinement(b.c, b.s, [](const std::string&) { return std::nullopt; });
  EXPECT_EQ(p0.runs.size(), b.c.runs.size());
  EXPECT_EQ(p0.rounds_planned, 0);
  EXPECT_FALSE(p0.complete);
}

TEST(RefineRuns, MaxRunsBoundsTheRefinedRuns) {
  for (long max_runs : {1L, 3L, 8L}) {
    Synthetic t(max_runs, 3);
    const RefinementPlan plan = t.run_all();
    EXPECT_EQ(static_cast<long>(plan.runs.size() - t.c.runs.size()), max_runs);
    EXPECT_EQ(plan.refined_points, max_runs);
  }
}

TEST(RefineSpec, CheckedWithTheRestOfTheSpec) {
  const std::string head = R"({"name": "r", "base": {"pipe": {"length": 0.05}},
    "grid": {"volume_fraction": [0.1, 0.2], "pipe.aspect_ratio": [4, 5]}, "refine": )";
  const Campaign c = campaign_from_json(Json::parse(head + kGood + "}"));
  const auto s = refine_of(c);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->by, "regime_name");
  try {
    campaign_from_json(Json::parse(head + R"({"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name",
                                              "rounds": 3, "max_runs": -2})" + "}"));
    FAIL() << "a negative max_runs was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.issues(), "refine.max_runs", "refine.max_runs = -2: must lie in"));
  }
  EXPECT_FALSE(refine_of(campaign_from_json(Json::parse(
      R"({"name": "r", "base": {"pipe": {"length": 0.05}}, "grid": {"volume_fraction": [0.1, 0.2]}})"))));
}
