#include "tests/bench/micro/bench_scenes.hpp"

#include <map>
#include <tuple>

#include "engine/init.hpp"
#include "engine/texture.hpp"

namespace pipeflow::bench {

Scene plain_scene(long grains, double friction, bool helix) {
  Json j = Json::parse(R"({"contact_model":"liggghts-hertz","volume_fraction":0.2,
      "pipe":{"aspect_ratio":5},"time":{"dt":5e-7,"duration":1,"transient":0}})");
  j["pipe"]["length"] = static_cast<double>(grains) / 3125.0;
  j["material"]["friction"] = friction;
  if (helix) j["pipe"]["texture"] = Json::parse(R"({"kind":"helix","pitch":0.05})");
  return scene_from_json(j);
}

namespace {
using Key = std::tuple<double, double, int>;
Key key_of(const Scene& s) {
  return {s.pipe.length, s.volume_fraction, static_cast<int>(s.pipe.texture.kind)};
}
struct Cached {
  std::vector<TextureSphere> texture;
  Particles particles;
};
const Cached& cached(const Scene& s) {
  static std::map<Key, Cached> cache;
  auto it = cache.find(key_of(s));
  if (it == cache.end()) {
    Cached c;
    c.texture = make_texture(s);
    c.particles = make_initial_state(s, c.texture).particles;
    it = cache.emplace(key_of(s), std::move(c)).first;
  }
  return it->second;
}
}  // namespace

const Particles& initial_state(const Scene& s) { return cached(s).particles; }
const std::vector<TextureSphere>& texture_of(const Scene& s) { return cached(s).texture; }

}  // namespace pipeflow::bench
