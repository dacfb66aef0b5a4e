// What is stored for a finished run (results_of) and recomputed from it (analyze_stored_run):
// the radial maps radial_s<k>, the onset series onsets_<kind>_s<k>, the segregation-growth and
// collision-rate scalars; runs stored without them (older versions) analyse to NaN, not errors.
// A resumed run keeps the radial profiles and onset counts bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "sweep/derived_results.hpp"
#include "sweep/run_results.hpp"
#include "sweep/scene_run.hpp"

using namespace pipeflow;

namespace {

Scene binary_scene() {
  return scene_from_json(Json::parse(
      R"({"volume_fraction":0.3,"initial":{"radial_speed":0.3},
          "pipe":{"length":0.05,"texture":{"kind":"helix","pitch":0.025}},
          "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0018,"volume_share":0.5}],
          "time":{"duration":0.01,"transient":0.002,"sample_interval":0.0005}})"));
}

const db::SeriesColumn* find_series(const db::RunResults& r, const std::string& name) {
  for (const auto& c : r.series)
    if (c.name == name) return &c;
  return nullptr;
}
const db::SpaceTimeMap* find_map(const db::RunResults& r, const std::string& name) {
  for (const auto& m : r.maps)
    if (m.name == name) return &m;
  return nullptr;
}

}  // namespace

TEST(RunResults, StoresRadialMapsOnsetSeriesAndTheirScalars) {
  const Scene s = binary_scene();
  SceneRunner run(s);
  while (run.advance()) {
  }
  const db::RunResults res = results_of(run, s);
  const auto counts = s.grain_counts();
  const double R = s.pipe_radius(), L = s.pipe.length;
  const std::size_t rows = run.recorder().samples.size();
  for (int sp = 0; sp < 2; ++sp) {
    const db::SpaceTimeMap* m = find_map(res, "radial_s" + std::to_string(sp));
    ASSERT_NE(m, nullptr) << sp;
    EXPECT_EQ(m->rows, static_cast<int>(rows));
    EXPECT_EQ(m->cols, 25);  // ceil(4 (R / d_ref)^2) at D/d = 5
    EXPECT_DOUBLE_EQ(m->dz, R * R / 25);
    EXPECT_DOUBLE_EQ(m->z0, 0.5 * m->dz);
    // Every row holds every grain of the species: sum of n pi dz L = N_s (float32 values: 1e-5).
    for (int r = 0; r < m->rows; ++r) {
      double grains = 0;
      for (int c = 0; c < m->cols; ++c) grains += m->data[static_cast<std::size_t>(r * m->cols + c)] * kPi * m->dz * L;
      ASSERT_NEAR(grains, static_cast<double>(counts[static_cast<std::size_t>(sp)]), 1e-5 * grains) << r;
    }
    // Onset series: cumulative (never decreasing), ending at the engine's counts.
    const ContactOnsets& end = run.engine().contact_onsets()[static_cast<std::size_t>(sp)];
    const std::int64_t ends[3] = {end.grain, end.wall, end.texture};
    const char* kinds[3] = {"grain", "wall", "texture"};
    for (int k = 0; k < 3; ++k) {
      const db::SeriesColumn* c = find_series(res, std::string("onsets_") + kinds[k] + "_s" + std::to_string(sp));
      ASSERT_NE(c, nullptr) << kinds[k];
      ASSERT_EQ(c->values.size(), rows);
      for (std::size_t i = 1; i < rows; ++i) ASSERT_GE(c->values[i], c->values[i - 1]);
      EXPECT_EQ(c->values.back(), static_cast<double>(ends[k]));
    }
    EXPECT_GT(end.grain, 0);
    EXPECT_GT(end.wall + end.texture, 0);
    EXPECT_GT(res.scalars.at("collision_rate_grain_s" + std::to_string(sp)), 0);
  }
  for (const char* n : {"radial_segregation", "radial_random", "radial_slope", "radial_slope_stderr",
                        "vfd_slope", "vfd_last_third_over_floor", "lacey_slope", "collision_rate_grain",
                        "collision_rate_texture_s0", "collision_rate_wall_s1"})
    EXPECT_TRUE(std::isfinite(res.scalars.at(n))) << n;
  EXPECT_EQ(res.scalars.at("segregation_species_small"), 1);
  EXPECT_EQ(res.scalars.at("segregation_species_large"), 0);
}

TEST(RunResults, RunsStoredWithoutRadialMapsOrOnsetsAnalyseToNaN) {
  const Scene s = binary_scene();
  SceneRunner run(s);
  while (run.advance()) {
  }
  db::RunResults full = results_of(run, s);
  // What an older pipeflow stored: no radial maps, no onset series.
  db::RunResults old = full;
  std::erase_if(old.maps, [](const db::SpaceTimeMap& m) { return m.name.rfind("radial_s", 0) == 0; });
  std::erase_if(old.series, [](const db::SeriesColumn& c) { return c.name.rfind("onsets_", 0) == 0; });
  const auto a = analyze_stored_run(s, full.series, full.maps, full.scalars, full.stop_reason);
  const auto b = analyze_stored_run(s, old.series, old.maps, old.scalars, old.stop_reason);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, value] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    // Everything from the radial maps (S_r, <u> per species, the core share) or the onsets.
    const bool needs_new = name.rfind("radial_", 0) == 0 || name.rfind("core_share", 0) == 0 ||
                           name.rfind("collision_rate_", 0) == 0;
    if (needs_new) {
      EXPECT_TRUE(std::isnan(b.at(name))) << name;
    } else if (std::isnan(value)) {
      EXPECT_TRUE(std::isnan(b.at(name))) << name;
    } else {
      EXPECT_EQ(b.at(name), value) << name;  // the axial indices do not depend on the new data
    }
  }
}

TEST(RunResults, ResumedRunKeepsRadialProfilesAndOnsets) {
  const Scene s = binary_scene();
  SceneRunner a(s);
  while (a.advance()) {
  }
  SceneRunner b(s);
  for (int k = 0; k < 7; ++k) b.advance();
  SceneRunner c(s, b.checkpoint());  // as a new process would
  while (c.advance()) {
  }
  EXPECT_EQ(a.recorder().radial.data, c.recorder().radial.data);
  ASSERT_EQ(a.recorder().onsets.size(), c.recorder().onsets.size());
  EXPECT_EQ(0, std::memcmp(a.recorder().onsets.data(), c.recorder().onsets.data(),
                           a.recorder().onsets.size() * sizeof(ContactOnsets)));
  EXPECT_GT(a.engine().contact_onsets()[0].grain, 0);
}

TEST(RunResults, OlderRunCheckpointFormatsAreRefusedByName) {
  const Scene s = binary_scene();
  SceneRunner b(s);
  b.advance();
  const std::vector<std::uint8_t> blob = b.checkpoint();
  ASSERT_EQ(std::string(blob.begin(), blob.begin() + 8), "FLOWRUN3");
  for (const char format : {'1', '2'}) {  // before radial profiles and onsets; before the adaptive step
    std::vector<std::uint8_t> older = blob;
    older[7] = static_cast<std::uint8_t>(format);
    try {
      SceneRunner c(s, older);
      FAIL() << "a format-" << format << " run checkpoint was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("format ") + format), std::string::npos) << e.what();
    }
  }
}
