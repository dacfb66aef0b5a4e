// Whole runs at every SIMD width give the same bits as the scalar grain loops and contact batches
// (engine/simd.hpp, engine/contact/batch.hpp), on a plain, a helix and a binary scene and a binary
// helix with the paper's law, and a checkpoint written at one width continues bit for bit at
// another. A width this CPU lacks cannot be compared: the test then ends in GTEST_SKIP naming it
// (after comparing the widths it has, whose failures still fail it), never in a silent pass.
//
// What a sanitizer build compares: it defines PIPEFLOW_ONE_STEP_LOOP (engine/CMakeLists.txt), so
// every engine, Scalar included, runs the force loop and the contact batches at W = 2
// (with_step_isa, engine/isa_dispatch.hpp): those are compared with themselves
// there. What differs between the engines in that build, and what these tests then check, is the
// kick/drift pass: the kernels at widths 2, 4 and 8 (engine/kernels/kick_drift.hpp) against
// Simulation::kick_drift_scalar, and a checkpoint carried across them. The per-width force loops
// against the scalar one are compared only in builds without sanitizers (the Release suite).
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"
#include "engine/material.hpp"
#include "engine/init.hpp"
#include "engine/simulation.hpp"
#include "engine/texture.hpp"
#include "test_support.hpp"

namespace pipeflow {
namespace {

Scene parse(const std::string& text) { return scene_from_json(Json::parse(text)); }

template <class F, class Law = LiggghtsHertzLaw>
std::unique_ptr<Engine> at_width(const Scene& s, const InitialState& init, const std::vector<TextureSphere>& tex,
                                 SimdIsa isa) {
  const double a_n = std::is_same_v<Law, BrilliantovLaw> ? scene_dissipation(s) : 0.0;
  return std::make_unique<Simulation<Law, F>>(s, init.particles, tex, a_n, isa);
}

template <class F, class Law = LiggghtsHertzLaw>
void check_scene(const char* text) {
  const Scene s = parse(text);
  const auto tex = make_texture(s);
  InitialState init = make_initial_state(s, tex);
  // Falls of 0.5, 1 and 1.5 m/s on top of the placement's radial motion: the grains move apart
  // (not only with the bulk), so that the lists are rebuilt and the grains permuted several
  // times within the compared steps, under every rebuild criterion.
  for (std::size_t i = 0; i < init.particles.size(); ++i)
    init.particles.v[i].z() = -0.5 * static_cast<double>(1 + i % 3);
  auto scalar = at_width<F, Law>(s, init, tex, SimdIsa::Scalar);
  scalar->advance(2000);
  std::stringstream ckp;
  scalar->save(ckp);
  scalar->advance(1000);
  std::string missing;
  for (SimdIsa isa : {SimdIsa::Sse2, SimdIsa::Avx2, SimdIsa::Avx512}) {
    if (!cpu_supports(isa)) {
      missing += (missing.empty() ? "" : ", ") + to_string(isa);
      continue;
    }
    auto e = at_width<F, Law>(s, init, tex, isa);
    e->advance(3000);
    test_support::expect_same_grains(*e, *scalar, to_string(isa) + " " + text);
    // Resumed at this width from the scalar run's checkpoint at step 2000.
    auto r = at_width<F, Law>(s, init, tex, isa);
    std::stringstream in(ckp.str());
    r->restore(in);
    r->advance(1000);
    test_support::expect_same_grains(*r, *scalar, "resumed at " + to_string(isa) + " " + text);
  }
  EXPECT_TRUE(cpu_supports(SimdIsa::Sse2));  // the x86-64 baseline: at least one width is compared
  EXPECT_GE(scalar->neighbor_builds(), 3) << text;  // rebuilds (and permutations) were compared
  EXPECT_GT(scalar->last_counters().pair_contacts + scalar->last_counters().wall_contacts, 0) << text;
  if (!missing.empty()) GTEST_SKIP() << "not on this CPU, so not compared: " << missing;
}

TEST(Simd, PlainPipeRunsGiveTheScalarBitsAtEveryWidth) {
  check_scene<Features<false, true, false>>(
      R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"pipe":{"length":0.05},"time":{"dt":5e-7}})");
}

TEST(Simd, HelixRunsGiveTheScalarBitsAtEveryWidth) {
  check_scene<Features<true, true, false>>(
      R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"time":{"dt":5e-7},
          "pipe":{"length":0.05,"texture":{"kind":"helix","pitch":0.05}}})");
}

TEST(Simd, BinaryRunsGiveTheScalarBitsAtEveryWidth) {
  check_scene<Features<false, true, true>>(
      R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"time":{"dt":5e-7},"pipe":{"length":0.05},
          "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0016,"volume_share":0.5}]})");
}

TEST(Simd, BrilliantovBinaryHelixRunsOfTheGeneralEngineGiveTheScalarBitsAtEveryWidth) {
  // Every feature compiled in (the General engine's Features), with the paper's law: the
  // contact batches (engine/contact/batch.hpp) at widths 2, 4 and 8 against width 1.
  check_scene<Features<true, true, true>, BrilliantovLaw>(
      R"({"volume_fraction":0.3,"time":{"dt":5e-7},
          "pipe":{"length":0.05,"texture":{"kind":"helix","pitch":0.05}},
          "species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0016,"volume_share":0.5}]})");
}

TEST(Simd, TheRunsChoiceIsOneThisCpuHas) {
  EXPECT_EQ(to_string(SimdIsa::Avx512), "avx512");  // the name PIPEFLOW_SIMD and summary.json use
  EXPECT_TRUE(cpu_supports(simd_isa()));
  // An engine asked for a set the CPU lacks runs the scalar loops instead.
  if (!cpu_supports(SimdIsa::Avx512)) {
    const Scene s = parse(R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"pipe":{"length":0.05}})");
    const auto tex = make_texture(s);
    using Plain = Features<false, true, false>;
    const auto e = at_width<Plain>(s, make_initial_state(s, tex), tex, SimdIsa::Avx512);
    EXPECT_EQ(e->simd(), SimdIsa::Scalar);
  }
}

}  // namespace
}  // namespace pipeflow
