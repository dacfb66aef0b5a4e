// The recorder's radial profiles n_s(rho, t) and onset rows, on grains placed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/engine.hpp"
#include "engine/observers.hpp"

using namespace pipeflow;

TEST(Recorder, RadialProfileBinsGrainsByRhoSquared) {
  // D/d = 5 with d_ref = 2.4 mm: R = 6 mm, bins = ceil(4 (R/d_ref)^2) = 25 of equal area
  // pi R^2 / 25; L = 0.05 m. Bin of a grain: floor(25 rho^2 / R^2).
  const Scene s = scene_from_json(Json::parse(R"({"pipe":{"length":0.05},
      "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0018,"volume_share":0.5}]})"));
  Particles p;
  p.add(Vec3(0, 0, 0.005), Vec3::Zero(), 0.0012, 2650, 0);          // rho = 0: bin 0
  p.add(Vec3(0, 0.003, 0.015), Vec3::Zero(), 0.0012, 2650, 0);      // rho^2/R^2 = 0.25: bin 6
  p.add(Vec3(0.0048, 0, 0.025), Vec3::Zero(), 0.0012, 2650, 0);     // 0.64: bin 16
  p.add(Vec3(-0.003, 0.004, 0.035), Vec3::Zero(), 0.0009, 2650, 1);  // rho = 5 mm, 0.694: bin 17
  auto e = make_engine(s, std::move(p), {});
  Recorder rec(s);
  rec.record(*e);
  ASSERT_EQ(rec.radial.bins, 25);
  EXPECT_NEAR(rec.radial.bin_width_rho2(), 0.006 * 0.006 / 25, 1e-18);
  const double one = 1 / (kPi * rec.radial.bin_width_rho2() * 0.05);  // one grain per bin [1/m^3]
  for (int b = 0; b < 25; ++b) {
    const bool s0 = b == 0 || b == 6 || b == 16, s1 = b == 17;
    EXPECT_NEAR(rec.radial.at(0, 0, b), s0 ? one : 0.0, 1e-6 * one) << b;
    EXPECT_NEAR(rec.radial.at(0, 1, b), s1 ? one : 0.0, 1e-6 * one) << b;
  }
  // One onset row per species, all zero: nothing touches.
  ASSERT_EQ(rec.onsets.size(), 2u);
  EXPECT_EQ(rec.onsets_at(0, 1).grain + rec.onsets_at(0, 1).wall + rec.onsets_at(0, 1).texture, 0);
}
