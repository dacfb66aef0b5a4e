// Steps a small scene with the installed engine and stores a number in the installed results
// library: prints the time, the grain count and the store's schema version.
#include <cstdio>

#include "db/store.hpp"
#include "engine/engine.hpp"
#include "engine/init.hpp"
#include "engine/scene.hpp"
#include "engine/texture.hpp"

int main(int argc, char** argv) {
  using namespace pipeflow;
  const Scene scene = scene_from_json(Json::parse(R"({"pipe": {"length": 0.05, "aspect_ratio": 4},
                                                      "time": {"dt": "auto", "duration": 0.01}})"));
  auto texture = make_texture(scene);
  InitialState init = make_initial_state(scene, texture);
  auto engine = make_engine(scene, std::move(init.particles), std::move(texture));
  engine->advance(100);
  const int version = argc > 1 ? db::Store::open(argv[1], {.create = true}).schema_version() : 0;
  std::printf("t = %.6g s, %zu grains, schema %d\n", engine->time(), engine->particles().size(), version);
  return engine->step_count() == 100 ? 0 : 1;
}
