// "dt": "adaptive" in SceneRunner (sweep/scene_run.cpp): the step of each sample interval follows
// the fastest approach speed of the interval before, deterministically; a checkpoint taken inside
// an interval resumes bit-identical; samples stay at whole multiples of sample_interval; and the
// overlap guard is relative to the elastic Hertz overlap at the measured approach speed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "engine/material.hpp"
#include "sweep/scene_run.hpp"

using namespace pipeflow;

namespace {

/// Grains thrown sideways at 2 m/s: impacts of up to ~4 m/s, ten times the rule's v_s.
Scene fast_scene(const char* dt = "\"adaptive\"") {
  return scene_from_json(Json::parse(std::string(R"({"volume_fraction":0.3,"pipe":{"length":0.04},
      "initial":{"radial_speed":2.0},"time":{"dt":)") + dt +
                                     R"(,"duration":0.0105,"transient":0.002,"sample_interval":0.0005}})"));
}

void run_to_end(SceneRunner& r) {
  while (r.advance()) {
  }
}

}  // namespace

TEST(AdaptiveStep, FollowsTheMeasuredApproachSpeed) {
  const Scene s = fast_scene();
  SceneRunner r(s);
  run_to_end(r);
  const RunSummary sum = r.summary();
  EXPECT_EQ(sum.stop_reason, "duration");
  // The impacts are faster than v_s = sqrt(g D) (0.34 m/s), so the step shrank below the auto
  // rule's; the smallest step is at most the rule at kAdaptiveSpeedMargin x the fastest approach
  // (it is that step unless the fastest approach came in the last interval).
  EXPECT_GT(sum.max_approach_speed, 5 * s.velocity_scale());
  EXPECT_LT(sum.dt, s.time.dt);
  EXPECT_GE(sum.dt, s.auto_time_step_at(kAdaptiveSpeedMargin * sum.max_approach_speed, 0.0005) * (1 - 1e-12));
  EXPECT_EQ(sum.dt_max, s.time.dt);  // the first interval uses the auto rule's step
  // 0.0105 s in 0.5 ms intervals: 21 samples, at whole multiples of the interval (the clock is set
  // at each interval's start; within it n steps of length / n add one rounding each).
  const auto& samples = r.recorder().samples;
  ASSERT_EQ(samples.size(), 21u);
  for (std::size_t k = 0; k < samples.size(); ++k)
    EXPECT_NEAR(samples[k].time, 0.0005 * static_cast<double>(k + 1), 1e-15 * 2000) << k;
  EXPECT_DOUBLE_EQ(r.engine().time(), 0.0105);
  // Deterministic: the same scene gives the same bits.
  SceneRunner again(s);
  run_to_end(again);
  ASSERT_EQ(again.recorder().samples.size(), samples.size());
  EXPECT_EQ(0, std::memcmp(again.recorder().samples.data(), samples.data(), samples.size() * sizeof(Sample)));
}

TEST(AdaptiveStep, ResumeInsideAnIntervalIsBitIdentical) {
  const Scene s = fast_scene();
  SceneRunner a(s);
  run_to_end(a);
  SceneRunner b(s);
  for (int k = 0; k < 9; ++k) b.advance(37);  // 37 steps: never an interval's end
  for (int k = 0; k < 6; ++k) b.advance();
  b.advance(11);
  SceneRunner c(s, b.checkpoint());  // as a new process would
  run_to_end(c);
  ASSERT_EQ(a.recorder().samples.size(), c.recorder().samples.size());
  EXPECT_EQ(0, std::memcmp(a.recorder().samples.data(), c.recorder().samples.data(),
                           a.recorder().samples.size() * sizeof(Sample)));
  EXPECT_EQ(a.recorder().maps.data, c.recorder().maps.data);
  EXPECT_EQ(a.summary().dt, c.summary().dt);
  EXPECT_EQ(a.summary().steps, c.summary().steps);
  EXPECT_EQ(a.summary().max_approach_speed, c.summary().max_approach_speed);
}

TEST(AdaptiveStep, AFixedStepRunIsUnchangedByTheMeasurement) {
  // A fixed step never changes, whatever the approach speeds: dt and dt_max are the scene's.
  const Scene s = fast_scene("5e-7");
  SceneRunner r(s);
  run_to_end(r);
  EXPECT_EQ(r.summary().dt, 5e-7);
  EXPECT_EQ(r.summary().dt_max, 5e-7);
  EXPECT_EQ(r.summary().steps, 21000);
  EXPECT_GT(r.summary().max_approach_speed, 1.0);
}

TEST(AdaptiveStep, ALastIntervalShorterThanAStepEndsOnTheDuration) {
  // 2 ms and 1e-7 s: the last interval is shorter than any step of the rule (~6e-6 s).
  const Scene s = scene_from_json(Json::parse(
      R"({"pipe":{"length":0.03},"time":{"dt":"adaptive","duration":0.0020001,"transient":0.0005,
          "sample_interval":0.0005}})"));
  SceneRunner r(s);
  run_to_end(r);
  EXPECT_EQ(r.summary().stop_reason, "duration");
  ASSERT_EQ(r.recorder().samples.size(), 5u);
  EXPECT_NEAR(r.engine().time(), 0.0020001, 1e-15);
  EXPECT_NEAR(r.summary().dt, 1e-7, 1e-15);
}

TEST(OverlapGuard, IsRelativeToTheHertzOverlapAtTheApproachSpeed) {
  const Scene s = scene_from_json(Json::parse("{}"));
  // Below the velocity scale the limit is the scale's; above it grows as v^(4/5).
  const double c = hertz_overlap_ratio_per_speed(s);
  EXPECT_DOUBLE_EQ(overlap_limit_ratio(s, 0.0), kOverlapGuardHertzMultiple * c * std::pow(s.velocity_scale(), 0.8));
  EXPECT_DOUBLE_EQ(overlap_limit_ratio(s, 17.0), kOverlapGuardHertzMultiple * c * std::pow(17.0, 0.8));
  // The converged head-on impacts at 17 m/s (performance.md: 0.080 d pair, 0.097 d wall, which
  // the old fixed 0.1 d guard nearly stopped) are well inside the limit.
  EXPECT_GT(overlap_limit_ratio(s, 17.0), 2 * 0.097);
}

TEST(OverlapGuard, NamesWhichLimitAnOverlapBreaks) {
  const Scene s = scene_from_json(Json::parse("{}"));
  const double at5 = overlap_limit_ratio(s, 5.0);  // 3 x 0.0596 = 0.179 d
  EXPECT_EQ(overlap_problem(s, 0.9 * at5, 5.0), "");
  EXPECT_NE(overlap_problem(s, 1.1 * at5, 5.0).find("elastic Hertz overlap"), std::string::npos);
  // 0.1 d at 0.3 m/s is far more than any impact that slow can make: the step is to blame.
  EXPECT_NE(overlap_problem(s, 0.1, 0.3).find("does not resolve"), std::string::npos);
  // The hint is what the user has not yet tried: the adaptive step for a fixed one; for an
  // adaptive one its floor speed or a fixed step (seen: a run of the segregation search).
  EXPECT_NE(overlap_problem(s, 0.1, 0.3).find("\"dt\": \"adaptive\""), std::string::npos);
  const Scene adaptive = scene_from_json(Json::parse(R"({"time": {"dt": "adaptive"}})"));
  const std::string why = overlap_problem(adaptive, 0.1, 0.3);
  EXPECT_NE(why.find("time.impact_speed"), std::string::npos) << why;
  EXPECT_EQ(why.find("\"dt\": \"adaptive\""), std::string::npos) << why;
  // Past the contact model's range the grains are too soft, whatever the speed.
  EXPECT_NE(overlap_problem(s, 0.31, 40.0).find("contact model's range"), std::string::npos);
  EXPECT_NE(overlap_problem(s, std::nan(""), 1.0), "");
}

TEST(OverlapGuard, StopsARunOfGrainsTooSoftForTheirImpacts) {
  // Y = 1e6 Pa at 10 m/s sideways: the elastic Hertz overlap of such an impact is about 0.57 d
  // (0.0164 (1e8/1e6)^0.4 10^0.8 against the wall), past the model's 0.3 d.
  const Scene s = scene_from_json(Json::parse(
      R"({"material":{"young_modulus":1e6},"volume_fraction":0.3,"pipe":{"length":0.04},
          "initial":{"radial_speed":10},"time":{"dt":5e-6,"duration":0.01,"sample_interval":0.0005}})"));
  SceneRunner r(s);
  try {
    run_to_end(r);
    FAIL() << "ran to the end; largest overlap " << r.summary().max_overlap_ratio;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("too soft"), std::string::npos) << e.what();
  }
}
