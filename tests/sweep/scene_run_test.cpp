// SceneRunner: a run resumed from a checkpoint ends bit-identical to an uninterrupted one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "sweep/scene_run.hpp"

using namespace pipeflow;

TEST(SceneRunner, ResumedRunEqualsUninterruptedRun) {
  const Scene s = scene_from_json(Json::parse(
      R"({"volume_fraction":0.3,"pipe":{"length":0.05,"texture":{"kind":"helix","pitch":0.025}},
          "time":{"duration":0.01,"transient":0.002,"sample_interval":0.0005}})"));
  SceneRunner a(s);
  while (a.advance()) {
  }
  SceneRunner b(s);
  for (int k = 0; k < 7; ++k) b.advance();
  const auto blob = b.checkpoint();
  SceneRunner c(s, blob);  // as a new process would
  while (c.advance()) {
  }
  ASSERT_EQ(a.recorder().samples.size(), c.recorder().samples.size());
  EXPECT_EQ(0, std::memcmp(a.recorder().samples.data(), c.recorder().samples.data(),
                           a.recorder().samples.size() * sizeof(Sample)));
  EXPECT_EQ(a.recorder().maps.data, c.recorder().maps.data);
  EXPECT_EQ(a.summary().mass_flux.mean, c.summary().mass_flux.mean);
  EXPECT_EQ(c.summary().stop_reason, "duration");
}

TEST(SceneRunner, StopsWhenJammed) {
  // jam_flux above any flux this run reaches: it counts as jammed after jam_time.
  const Scene s = scene_from_json(Json::parse(
      R"({"pipe":{"length":0.05},"time":{"duration":0.05,"sample_interval":0.001},
          "stop":{"jam_time":0.005,"jam_flux":100}})"));
  SceneRunner r(s);
  while (r.advance()) {
  }
  EXPECT_EQ(r.summary().stop_reason, "jammed");
  EXPECT_NEAR(r.engine().time(), 0.005, 1e-12);
}

namespace {
/// The batch-means standard error of the mean flux of samples[0, n) (n a multiple of 10), from
/// its definition and independently of analysis/batch_means: 10 equal batches, the sample
/// standard deviation of their means over sqrt(10) [kg/s].
double flux_stderr(const std::vector<Sample>& samples, std::size_t n) {
  const std::size_t per = n / 10;
  double means[10] = {}, mean = 0, ss = 0;
  for (std::size_t b = 0; b < 10; ++b) {
    for (std::size_t k = 0; k < per; ++k) means[b] += samples[b * per + k].mass_flux;
    means[b] /= static_cast<double>(per);
    mean += means[b] / 10;
  }
  for (double m : means) ss += (m - mean) * (m - mean);
  return std::sqrt(ss / 9 / 10);
}
}  // namespace

TEST(SceneRunner, StopsWhenConverged) {
  // The rule (docs/scene.md, stop.flux_stderr): from 100 samples after the transient on, tested
  // every 10 samples, the run stops at the first test at which the batch-means standard error of
  // the mean flux is at most the target. Targets taken from the same run to its full duration:
  // its standard error at the first test (met there: stops at 100 samples), and just below the
  // smallest at any test (never met: runs to its duration; a rule that stopped at 100 samples
  // whatever the error, as a target of 1e3 kg/s could not tell, fails here). Where the error falls
  // to a new low at a later test (not in this accelerating column, whose error grows), also
  // between that and the low before it (stops exactly there).
  const Scene base = scene_from_json(Json::parse(
      R"({"pipe":{"length":0.05},"time":{"duration":0.1,"transient":0.0,"sample_interval":0.0005}})"));
  SceneRunner full(base);
  while (full.advance()) {
  }
  const std::vector<Sample>& all = full.recorder().samples;
  ASSERT_EQ(all.size(), 200u);
  std::vector<std::pair<double, std::size_t>> cases;  // (target [kg/s], samples at the stop; 0: none)
  double lowest = flux_stderr(all, 100);
  cases.emplace_back(lowest, 100);
  for (std::size_t n = 110; n <= all.size(); n += 10) {
    const double se = flux_stderr(all, n);
    if (se < lowest) cases.emplace_back(0.5 * (se + lowest), n);
    lowest = std::min(lowest, se);
  }
  cases.emplace_back(0.99 * lowest, 0);
  for (const auto& [target, stop_at] : cases) {
    SCOPED_TRACE(testing::Message() << "target " << target << " kg/s, expected stop at " << stop_at << " samples");
    Scene s = base;
    s.stop.flux_stderr = target;
    SceneRunner r(s);
    while (r.advance()) {
    }
    const std::size_t n = r.recorder().samples.size();
    EXPECT_EQ(r.summary().stop_reason, stop_at ? "converged" : "duration");
    ASSERT_EQ(n, stop_at ? stop_at : all.size());
    EXPECT_EQ(0, std::memcmp(r.recorder().samples.data(), all.data(), n * sizeof(Sample)));  // the same run
    if (stop_at) {
      EXPECT_LE(r.summary().mass_flux.stderr_, target);
      EXPECT_NEAR(r.summary().mass_flux.stderr_, flux_stderr(all, n), 1e-12 * target);
    }
  }
}
