// SceneRunner: a run resumed from a checkpoint ends bit-identical to an uninterrupted one.
#include <gtest/gtest.h>

#include <cstring>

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

TEST(SceneRunner, StopsWhenConverged) {
  const Scene s = scene_from_json(Json::parse(
      R"({"pipe":{"length":0.05},"time":{"duration":0.1,"transient":0.0,"sample_interval":0.0005},
          "stop":{"flux_stderr":1e3}})"));
  SceneRunner r(s);
  while (r.advance()) {
  }
  EXPECT_EQ(r.summary().stop_reason, "converged");
  EXPECT_EQ(r.recorder().samples.size(), 100u);  // the first point with 10 batches of 10 samples
}
