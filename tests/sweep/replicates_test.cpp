// Replicates until the error bar is small (sweep/replicates.hpp, replicate_spec.hpp,
// replicate_runs.hpp, replicate_table.hpp): the rule stops at the target on synthetic noise and
// at max; the spec block names its bad fields; the planned seeds are the same however often the
// plan is replayed; the aggregate folds the seeds of a point.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "sweep/replicate_runs.hpp"
#include "sweep/replicate_spec.hpp"
#include "sweep/replicate_table.hpp"

using namespace pipeflow;
using namespace pipeflow::replicates;

namespace {

/// Gaussian noise from a fixed linear congruential stream (Box-Muller).
struct Noise {
  std::uint64_t s;
  double uniform() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(s >> 11) + 0.5) / 9007199254740992.0;
  }
  double gauss() { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * M_PI * uniform()); }
};

/// Runs the rule on one point as the campaign does: seeds wanted, then their values, until done.
/// `ends` gets the number of seeds at the end of each round.
std::vector<double> replicate(Noise& noise, double mean, double sigma, const Rule& rule,
                              std::vector<std::size_t>& ends) {
  std::vector<double> values;
  ends.clear();
  while (true) {
    const std::size_t want = seeds_wanted(values.size(), values, rule);
    if (want <= values.size()) return values;
    while (values.size() < want) values.push_back(mean + sigma * noise.gauss());
    ends.push_back(values.size());
  }
}

bool met_with(const std::vector<double>& v, std::size_t n, const Rule& rule) {
  return target_met(stats_of(std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n))), rule);
}

}  // namespace

TEST(Replicates, StatsOfKnownValues) {
  const Stats s = stats_of({1, 2, 3});
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.mean, 2);
  EXPECT_NEAR(s.error, 1 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(s.error_rel, 0.5 / std::sqrt(3.0), 1e-15);
  EXPECT_TRUE(std::isinf(stats_of({5}).error));
  EXPECT_EQ(stats_of({2, 2}).error_rel, 0);
}

TEST(Replicates, StopAtTheTargetOnSyntheticNoise) {
  // 1 % noise around 1, target 0.5 %: about 4 seeds; every point ends within the target, and the
  // rule stops as soon as it is met: at the end of every round before the last the target was
  // missed, and where the last round added one seed, one seed fewer would not have met it. (A
  // round that adds several seeds is the rule's prediction, ceil(n (error / target)^2); the seeds
  // inside it are not looked at one by one, so only its start is required to miss.)
  const Rule rule{0.005, 2, 30};
  Noise noise{42};
  int beyond_min = 0, one_seed_last = 0;
  for (int point = 0; point < 200; ++point) {
    std::vector<std::size_t> ends;
    const auto v = replicate(noise, 1.0, 0.01, rule, ends);
    ASSERT_TRUE(target_met(stats_of(v), rule) || v.size() == rule.max) << "point " << point;
    EXPECT_GE(v.size(), rule.min);
    EXPECT_LE(v.size(), rule.max);
    ASSERT_FALSE(ends.empty());
    EXPECT_EQ(ends.front(), rule.min) << "point " << point;
    EXPECT_EQ(ends.back(), v.size()) << "point " << point;
    for (std::size_t r = 0; r + 1 < ends.size(); ++r)
      EXPECT_FALSE(met_with(v, ends[r], rule)) << "point " << point << ": met at " << ends[r] << " seeds, "
                                               << "yet went on to " << v.size();
    if (ends.size() >= 2 && ends.back() == ends[ends.size() - 2] + 1) {
      ++one_seed_last;
      EXPECT_FALSE(met_with(v, v.size() - 1, rule)) << "point " << point;
    }
    if (v.size() > rule.min) ++beyond_min;
  }
  // Both cases above occurred (else the loop proved nothing about stopping).
  EXPECT_GT(beyond_min, 0);
  EXPECT_GT(one_seed_last, 0);
}

TEST(Replicates, StopAtMaxWhenTheTargetIsOutOfReach) {
  const Rule rule{0.001, 2, 8};  // 10 % noise needs ~10,000 seeds
  Noise noise{7};
  for (int point = 0; point < 50; ++point) {
    std::vector<std::size_t> ends;
    const auto v = replicate(noise, 2.0, 0.2, rule, ends);
    EXPECT_EQ(v.size(), 8u);
    EXPECT_FALSE(target_met(stats_of(v), rule));
  }
}

TEST(Replicates, MinSeedsAlwaysEvenWithoutNoise) {
  const Rule rule{0.01, 3, 8};
  EXPECT_EQ(seeds_wanted(1, {1.0}, rule), 3u);
  EXPECT_EQ(seeds_wanted(3, {1.0, 1.0, 1.0}, rule), 3u);  // met: no more
  // A seed without the result (failed for good) counts as run, not as a value.
  EXPECT_EQ(seeds_wanted(8, {1.0, 2.0}, rule), 8u);
  EXPECT_GT(seeds_wanted(3, {1.0, 2.0}, rule), 3u);
}

namespace {
std::vector<InputIssue> issues_of(const std::string& block, std::vector<Axis> axes = {}) {
  std::vector<InputIssue> issues;
  const Json j = Json::parse(block);
  read_replicates_block(&j, axes, issues);
  return issues;
}
bool has(const std::vector<InputIssue>& v, const std::string& text) {
  for (const auto& i : v)
    if (i.text().find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(ReplicateSpec, ReadsAGoodBlockAndNamesBadFields) {
  EXPECT_TRUE(issues_of(R"({"result": "mass_flux_mean", "stderr_rel": 0.01, "min": 2, "max": 8})").empty());
  EXPECT_TRUE(has(issues_of(R"({"result": "mass_flux_mean", "stderr_rel": 0.01, "min": 2, "max": 1})"),
                  "replicates.max = 1: must be >= min"));
  EXPECT_TRUE(has(issues_of(R"({"result": "mass_flux_mean", "stderr_rel": 0.01, "min": 1, "max": 8})"),
                  "replicates.min = 1: must lie in [2,"));
  EXPECT_TRUE(has(issues_of(R"({"result": "mass_flux_mean", "stderr_rel": 0, "min": 2, "max": 8})"),
                  "replicates.stderr_rel = 0: must lie in (0, 1)"));
  EXPECT_TRUE(has(issues_of(R"({"result": "regime", "stderr_rel": 0.1, "min": 2, "max": 8})"), "replicates.result = \"regime\""));
  EXPECT_TRUE(has(issues_of(R"({"result": "mass_flux_mean", "stderr_rel": 0.01, "min": 2, "max": 8, "seeds": 3})"),
                  "replicates.seeds"));
  EXPECT_TRUE(has(issues_of(R"({"stderr_rel": 0.01, "min": 2, "max": 8})"), "replicates.result"));
  EXPECT_TRUE(has(issues_of(R"({"result": "mass_flux_mean", "stderr_rel": 0.01, "min": 2, "max": 8})",
                            {{"initial.seed", {1, 2}, -1}}),
                  "also an axis of \"grid\""));
}

TEST(ReplicateRuns, SameSeedsHoweverOftenReplayedAndTheyStop) {
  const Json spec = Json::parse(R"({"name": "rep", "base": {"pipe": {"length": 0.05}, "time": {"duration": 0.1}},
    "grid": {"volume_fraction": [0.1, 0.2, 0.3]},
    "replicates": {"result": "mass_flux_mean", "stderr_rel": 0.004, "min": 2, "max": 6}})");
  const Campaign c = campaign_from_json(spec);
  const auto reps = replicates_of(c.spec);
  ASSERT_TRUE(reps);
  // Synthetic results: point k has 1 % noise times k (so point 1 stops early, point 3 at max).
  std::map<std::string, double> value;
  std::map<std::string, int> point_of;
  for (std::size_t k = 0; k < c.runs.size(); ++k) point_of[c.runs[k].run_id] = static_cast<int>(k) + 1;
  Noise noise{3};
  std::set<std::string> final_runs;
  for (const auto& r : c.runs) final_runs.insert(r.run_id);
  auto outcome = [&](const std::string& id) -> std::optional<std::optional<double>> {
    if (!final_runs.count(id)) return std::nullopt;
    return std::optional<double>{value.at(id)};
  };
  for (const auto& r : c.runs) value[r.run_id] = 1 + 0.01 * point_of[r.run_id] * noise.gauss();
  std::vector<std::string> previous;
  for (int session = 0; session < 20; ++session) {
    auto points = c.runs;
    const ReplicatePlan plan = plan_replicates(points, c.spec["base"], *reps, outcome);
    std::vector<std::string> ids;
    for (const auto& r : plan.runs) ids.push_back(r.run_id);
    // A replay extends the previous plan and never changes it.
    ASSERT_GE(ids.size(), previous.size());
    EXPECT_TRUE(std::equal(previous.begin(), previous.end(), ids.begin()));
    previous = ids;
    for (const auto& r : points) EXPECT_EQ(r.grid_values.back().first, kSeedAxis);
    if (plan.complete) break;
    for (const auto& r : plan.runs) {
      if (final_runs.insert(r.run_id).second) {
        // The point of a seed: the one whose volume fraction it has.
        int k = 0;
        for (const auto& p : c.runs)
          if (p.scene.volume_fraction == r.scene.volume_fraction) k = point_of[p.run_id];
        value[r.run_id] = 1 + 0.01 * k * noise.gauss();
        EXPECT_EQ(r.grid_values.back().second.get<std::uint64_t>(), r.scene.initial.seed);
      }
    }
  }
  // Seeds per point: at least min, at most max, and the last point (3 % noise) needs the most.
  std::map<double, int> seeds;
  auto points = c.runs;
  const ReplicatePlan plan = plan_replicates(points, c.spec["base"], *reps, outcome);
  EXPECT_TRUE(plan.complete);
  for (const auto& p : c.runs) seeds[p.scene.volume_fraction] = 1;
  for (const auto& r : plan.runs) ++seeds[r.scene.volume_fraction];
  for (const auto& [phi, n] : seeds) {
    EXPECT_GE(n, 2) << phi;
    EXPECT_LE(n, 6) << phi;
  }
  EXPECT_EQ(seeds[0.3], 6);
}

TEST(ReplicateTable, FoldsTheSeedsOfAPoint) {
  db::Table t;
  t.columns = {"run_id", "volume_fraction", "initial.seed", "state", "mass_flux_mean", "regime"};
  t.rows = {{std::string("a"), 0.1, 1.0, std::string("done"), 1.0, 1.0},
            {std::string("b"), 0.2, 1.0, std::string("done"), 4.0, 3.0},
            {std::string("c"), 0.1, 2.0, std::string("done"), 3.0, 1.0},
            {std::string("d"), 0.1, 3.0, std::string("pending"), nullptr, nullptr},
            {std::string("e"), 0.2, 2.0, std::string("done"), 4.0, 2.0}};
  const db::Table a = aggregate_seeds(t, "initial.seed", "mass_flux_mean", Rule{0.1, 2, 8});
  ASSERT_EQ(a.rows.size(), 2u);
  const std::vector<std::string> cols = {"run_id", "volume_fraction", "state", "mass_flux_mean", "regime", "seed_runs",
                                         "seeds", "mass_flux_mean_seed_stderr", "mass_flux_mean_seed_stderr_rel",
                                         "seed_target_met"};
  EXPECT_EQ(a.columns, cols);
  EXPECT_EQ(std::get<std::string>(a.rows[0][0]), "a");
  EXPECT_DOUBLE_EQ(std::get<double>(a.rows[0][3]), 2.0);
  EXPECT_EQ(std::get<std::int64_t>(a.rows[0][5]), 3);
  EXPECT_EQ(std::get<std::int64_t>(a.rows[0][6]), 2);
  EXPECT_DOUBLE_EQ(std::get<double>(a.rows[0][7]), 1.0);
  EXPECT_EQ(std::get<std::int64_t>(a.rows[0][9]), 0);   // 50 % > 10 %
  EXPECT_EQ(std::get<std::int64_t>(a.rows[1][9]), 1);   // no spread
  EXPECT_DOUBLE_EQ(std::get<double>(a.rows[1][4]), 2.0);  // regime: tie of 2 and 3, the lower code
}
