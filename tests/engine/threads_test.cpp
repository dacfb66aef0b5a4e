// Threads inside a run (Engine::set_threads; engine/chunked_step.hpp): a run on 2, 3
// or 7 threads gives the serial run's bits - positions, velocities, forces, histories, contact
// flags and onsets, counters and the wall impulse - on a plain, a helix and a binary scene, at the
// scalar oracle's width and at the CPU's, and a checkpoint written at one thread count continues
// bit for bit at another. Bit equality, not a tolerance: the chunked step applies every sum in the
// serial loop's order, so there is no rounding difference to allow for.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <sstream>
#include <vector>

#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/texture.hpp"
#include "test_support.hpp"

namespace pipeflow {
namespace {

Scene parse(const std::string& text) { return scene_from_json(Json::parse(text)); }

void expect_same_state(const Engine& a, const Engine& b, const std::string& at) {
  test_support::expect_same_grains(a, b, at);
  // The whole checkpoint: histories, touch flags, lists, clock, counters, onsets.
  std::stringstream sa, sb;
  a.save(sa);
  b.save(sb);
  EXPECT_TRUE(sa.str() == sb.str()) << at << ": checkpoints differ";
  const double ia = a.interval_wall_impulse_z(), ib = b.interval_wall_impulse_z();
  EXPECT_EQ(0, std::memcmp(&ia, &ib, sizeof ia)) << at << ": wall impulse " << ia << " vs " << ib;
  const StepCounters &ca = a.last_counters(), &cb = b.last_counters();
  EXPECT_EQ(ca.pair_contacts, cb.pair_contacts) << at;
  EXPECT_EQ(ca.wall_contacts, cb.wall_contacts) << at;
  EXPECT_EQ(ca.texture_contacts, cb.texture_contacts) << at;
  EXPECT_EQ(0, std::memcmp(&ca.wall_force_z, &cb.wall_force_z, sizeof(double))) << at;
}

void check_scene(const char* text, EngineChoice choice) {
  const Scene s = parse(text);
  const auto tex = make_texture(s);
  InitialState init = make_initial_state(s, tex);
  // Falls of 0.5-1.5 m/s so that the lists are rebuilt (and the grains permuted) during the run.
  for (std::size_t i = 0; i < init.particles.size(); ++i)
    init.particles.v[i].z() = -0.5 * static_cast<double>(1 + i % 3);
  const std::string what = std::string(choice == EngineChoice::General ? "general " : "specialised ") + text;
  auto serial = make_engine(s, init.particles, tex, choice);
  serial->advance(2000);
  std::stringstream serial_ckp;
  serial->save(serial_ckp);
  serial->advance(1000);
  ASSERT_GE(serial->neighbor_builds(), 3) << what;  // rebuilds happened within the compared steps
  ASSERT_GT(serial->last_counters().pair_contacts, 0) << what;

  // Three threads even on a 2-core machine (TBB's default allows cores - 1 workers).
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 3);
  tbb::task_arena arena(3);
  // Sanitizer builds (the CI quick pass) run 2 and 7 (7 chunks on 3 threads); 3 adds little there
  // and cost 8 s of ASan time on the binary scene alone (29 -> 21 s). The Release suite runs all three.
#ifdef PIPEFLOW_ONE_STEP_LOOP
  const std::vector<int> counts{2, 7};
#else
  const std::vector<int> counts{2, 3, 7};
#endif
  arena.execute([&] {
    for (int threads : counts) {
      const std::string at = std::to_string(threads) + " threads, " + what;
      auto e = make_engine(s, init.particles, tex, choice);
      e->set_threads(threads, 0);  // 0: thread this small scene too
      e->advance(1200);            // several calls: the chunks are set up again at each
      e->set_threads(1);           // a share can fall back to one thread, and rise again
      e->advance(400);
      e->set_threads(threads, 0);
      e->advance(400);
      std::stringstream ckp;
      e->save(ckp);
      e->advance(1000);
      expect_same_state(*e, *serial, at);
      // The serial run's checkpoint continued on threads, and this run's continued serially.
      std::stringstream in(serial_ckp.str());
      auto r = make_engine(s, init.particles, tex, choice);
      r->restore(in);
      r->set_threads(threads, 0);
      r->advance(1000);
      expect_same_state(*r, *serial, "resumed on " + at);
      auto back = make_engine(s, init.particles, tex, choice);
      back->restore(ckp);
      back->advance(1000);
      expect_same_state(*back, *serial, "resumed serially from " + at);
    }
  });
}

constexpr const char* kPlain =
    R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"pipe":{"length":0.05},"time":{"dt":5e-7}})";
constexpr const char* kHelix = R"({"contact_model":"brilliantov","volume_fraction":0.3,"time":{"dt":5e-7},
    "pipe":{"length":0.05,"texture":{"kind":"helix","pitch":0.05}}})";
constexpr const char* kBinary = R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"time":{"dt":5e-7},
    "pipe":{"length":0.05},"species":[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0016,"volume_share":0.5}]})";
constexpr const char* kFrictionless = R"({"contact_model":"liggghts-hertz","volume_fraction":0.3,"time":{"dt":5e-7},
    "pipe":{"length":0.05},"material":{"friction":0}})";

TEST(Threads, PlainRunsGiveTheSerialBits) {
  check_scene(kPlain, EngineChoice::Specialized);
  check_scene(kPlain, EngineChoice::General);
}
TEST(Threads, HelixRunsGiveTheSerialBits) { check_scene(kHelix, EngineChoice::Specialized); }
TEST(Threads, BinaryRunsGiveTheSerialBits) {
  check_scene(kBinary, EngineChoice::Specialized);
  check_scene(kBinary, EngineChoice::General);
}
TEST(Threads, FrictionlessRunsGiveTheSerialBits) { check_scene(kFrictionless, EngineChoice::Specialized); }

TEST(Threads, SmallScenesStaySerial) {
  // Below the threshold the threaded engine is the serial one (same bits, trivially), and the
  // threshold is what set_threads was given.
  const Scene s = parse(kPlain);
  const auto tex = make_texture(s);
  auto e = make_engine(s, make_initial_state(s, tex).particles, tex);
  e->set_threads(4);
  EXPECT_EQ(e->threads(), 4);
  EXPECT_LT(e->particles().size(), kParallelMinGrains);
  EXPECT_EQ(e->threads_used(), 1);  // below the default threshold: serial
  e->set_threads(4, 0);
  EXPECT_EQ(e->threads_used(), 4);
  e->set_threads(0);
  EXPECT_EQ(e->threads(), 1);  // at least one
}

}  // namespace
}  // namespace pipeflow
