// Engine::set_time_step: velocity Verlet with a step that changes between steps (the "dt":
// "adaptive" runs of sweep/scene_run.cpp). Free fall is integrated exactly by velocity Verlet for
// any sequence of steps (constant acceleration: x_{n+1} = x_n + h v_n + h^2 g / 2 exactly), so a
// changing step must leave it exact to rounding; and a checkpoint holds the step and the clock.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "engine/types.hpp"
#include "test_support.hpp"

using namespace pipeflow;

namespace {

/// Grains at rest in a dilute pipe, no lateral speed: they fall together and never touch.
Scene falling_scene() {
  return scene_from_json(Json::parse(
      R"({"volume_fraction":0.05,"pipe":{"length":0.05},"initial":{"radial_speed":0},
          "time":{"dt":"adaptive","duration":0.05,"sample_interval":0.001}})"));
}

}  // namespace

TEST(VariableStep, FreeFallStaysExactAcrossStepChanges) {
  const Scene s = falling_scene();
  auto e = test_support::fresh_engine(s);
  const Particles z0 = e->particles();
  const double steps[] = {s.time.dt, 0.37 * s.time.dt, 1.9 * s.time.dt, s.time.dt / 3};
  for (int round = 0; round < 3; ++round) {
    for (double h : steps) {
      e->set_time_step(h, e->time());
      e->advance(41);
    }
  }
  const double t = e->time(), L = s.pipe.length;
  double expected_t = 0;
  for (double h : steps) expected_t += 3 * 41 * h;
  EXPECT_NEAR(t, expected_t, 1e-15 * 500);  // 500 additions of the clock, each exact to 1 ulp
  ASSERT_EQ(e->last_counters().pair_contacts + e->last_counters().wall_contacts, 0);
  const double fall = 0.5 * kGravity * t * t;  // [m]
  for (std::size_t i = 0; i < e->particles().size(); ++i) {
    // Synchronised velocity -g t: exact to rounding (1e-12 relative covers 500 kicks).
    EXPECT_NEAR(e->velocity(i).z(), -kGravity * t, 1e-12 * kGravity * t) << i;
    EXPECT_EQ(e->particles().x[i].x(), z0.x[i].x());
    double dz = std::fmod(z0.x[i].z() - fall - e->particles().x[i].z(), L);
    if (dz > 0.5 * L) dz -= L;
    if (dz < -0.5 * L) dz += L;
    EXPECT_NEAR(dz, 0.0, 1e-12) << i;  // [m], rounding of ~500 drifts of a few cm
  }
}

TEST(VariableStep, SettingTheStepKeepsTheSynchronisedVelocity) {
  const Scene s = scene_from_json(Json::parse(
      R"({"volume_fraction":0.3,"pipe":{"length":0.03},"initial":{"radial_speed":1.0},
          "time":{"dt":"adaptive","duration":0.01,"sample_interval":0.001}})"));
  auto e = test_support::fresh_engine(s);
  e->advance(200);  // grains in contact now: the forces are not only gravity
  ASSERT_GT(e->last_counters().pair_contacts, 0);
  std::vector<Vec3> before;
  for (std::size_t i = 0; i < e->particles().size(); ++i) before.push_back(e->velocity(i));
  const double t = e->time();
  e->set_time_step(0.41 * e->dt(), t);
  EXPECT_EQ(e->time(), t);
  EXPECT_EQ(e->clock_step(), e->step_count());
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_LE((e->velocity(i) - before[i]).norm(), 1e-15 * (1 + before[i].norm())) << i;
}

TEST(VariableStep, CheckpointHoldsTheStepAndTheClock) {
  const Scene s = scene_from_json(Json::parse(
      R"({"volume_fraction":0.3,"pipe":{"length":0.03},"initial":{"radial_speed":1.0},
          "time":{"dt":"adaptive","duration":0.01,"sample_interval":0.001}})"));
  auto a = test_support::fresh_engine(s);
  a->advance(100);
  a->set_time_step(0.6 * s.time.dt, a->time());
  a->advance(77);
  std::stringstream ckpt;
  a->save(ckpt);
  auto b = restore_engine(s, ckpt);
  EXPECT_EQ(b->dt(), a->dt());
  EXPECT_EQ(b->time(), a->time());
  EXPECT_EQ(b->clock_step(), a->clock_step());
  EXPECT_EQ(b->interval_max_approach_speed(), a->interval_max_approach_speed());
  a->advance(150);
  b->advance(150);
  for (std::size_t i = 0; i < a->particles().size(); ++i) {
    EXPECT_EQ(a->particles().x[i], b->particles().x[i]) << i;
    EXPECT_EQ(a->particles().v[i], b->particles().v[i]) << i;
  }
  // A fixed-step scene still refuses a checkpoint written with another step.
  Scene fixed = s;
  fixed.time.dt_adaptive = false;
  std::stringstream again;
  a->save(again);
  EXPECT_THROW(restore_engine(fixed, again), std::runtime_error);
}
