#include "engine/engine.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <istream>
#include <ostream>
#include <stdexcept>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"
#include "engine/simulation_factory.hpp"
#include "engine/texture.hpp"

namespace pipeflow {

std::string EngineVariant::describe() const {
  std::string s = to_string(law);
  s += texture ? "+texture" : "";
  s += friction ? "+friction" : "+frictionless";
  s += polydisperse ? "+polydisperse" : "+monodisperse";
  return s;
}

Engine::Engine(Scene scene, Particles p, std::vector<TextureSphere> texture, double a_n, SimdIsa isa)
    : scene_(std::move(scene)), p_(std::move(p)), texture_(std::move(texture)),
      dt_(scene_.time.dt), a_n_(a_n), onsets_(scene_.species.size()),
      simd_(cpu_supports(isa) ? isa : SimdIsa::Scalar) {  // never a set this CPU lacks
  p_.wall_touch.resize(p_.size(), 0);  // a state built without the flags touches nothing yet
}

std::int64_t Engine::neighbor_builds() const { return neighbors().builds; }

std::vector<std::uint32_t> Engine::contact_counts() const {
  const NeighborList& nl = neighbors();
  std::vector<std::uint32_t> n(p_.size(), 0);
  for (std::size_t i = 0; i + 1 < nl.start.size() && i < n.size(); ++i)
    for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k)
      if (nl.touch[k]) {
        ++n[i];
        ++n[nl.partner[k]];
      }
  for (std::size_t i = 0; i + 1 < nl.tstart.size() && i < n.size(); ++i)
    for (std::uint32_t k = nl.tstart[i]; k < nl.tstart[i + 1]; ++k) n[i] += nl.ttouch[k] ? 1u : 0u;
  for (std::size_t i = 0; i < p_.wall_touch.size() && i < n.size(); ++i) n[i] += p_.wall_touch[i] ? 1u : 0u;
  return n;
}

void Engine::set_time_step(double dt, double t) {
  // v_{n-1/2} = v_n - h_old/2 a_n  ->  v_n - h_new/2 a_n: add (h_old - h_new)/2 a_n.
  const double shift = 0.5 * (dt_ - dt);
  if (shift != 0) {
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] += (shift * p_.inv_mass[i]) * p_.f[i];
      p_.omega[i] += (shift * p_.inv_inertia[i]) * p_.tau[i];
    }
  }
  dt_ = dt;
  t0_ = t;
  step0_ = step_;
}

std::size_t parallel_min_grains() {
  static const std::size_t n = [] {
    const char* v = std::getenv("PIPEFLOW_THREAD_MIN_GRAINS");
    if (!v || !*v) return kParallelMinGrains;
    char* end = nullptr;
    errno = 0;
    const unsigned long long x = std::strtoull(v, &end, 10);
    if (*v == '-' || *end != '\0' || errno == ERANGE)
      throw std::invalid_argument(std::string("PIPEFLOW_THREAD_MIN_GRAINS = '") + v +
                                  "': expected a non-negative whole number of grains");
    return static_cast<std::size_t>(x);
  }();
  return n;
}

RebuildCriterion Engine::rebuild_criterion() const { return neighbors().criterion; }

void Engine::set_rebuild_criterion(RebuildCriterion c) {
  if (static_cast<std::uint32_t>(c) > static_cast<std::uint32_t>(RebuildCriterion::BulkRelativeTextured))
    throw std::invalid_argument("unknown rebuild criterion");
  if (c == RebuildCriterion::BulkRelative && !texture_.empty())
    throw std::invalid_argument("the bulk-relative rebuild criterion needs a wall without texture");
  neighbors().criterion = c;
}

double Engine::neighbor_skin() const { return neighbors().skin(); }

void Engine::set_skin_rule(const SkinRule& rule) { neighbors().set_rule(rule); }

namespace {
// The first list build's skin, s0 = clamp(kFirstSkin sqrt(dt / kFirstSkinDt), kFirstSkin,
// kFirstSkinMax) d_min (docs/physics.md, "Skin"; the later builds': skin_rule). Verlet skin s: the
// overhead per step is a rebuild every s / (2 v dt) steps plus pair checks growing with s, so the
// optimum grows as sqrt(dt) (docs/history/performance-log.md, "Skin at large steps").
/// The skin at the anchor step and below it [d_min]: the middle of the range where the cost was
/// flat (the log section above).
constexpr double kFirstSkin = 0.1;
/// The anchor step [s]: the benchmark scenes' step (Table I), where kFirstSkin was measured.
constexpr double kFirstSkinDt = 5e-7;
/// The cap [d_min]: the best of 0.15 / 0.2 / 0.3 d_min at the auto step 8.3e-6 s once list builds
/// became cheap (per-cell stencil).
constexpr double kFirstSkinMax = 0.2;

// The later builds' rule s = kSkinGain sqrt(u d_min), within [kSkinMin, kSkinMax] d_min (u the
// last build's displacement rate, m per step), held while within a factor SkinRule::kHold
// (SkinRule::next). The best gain depends on the step (docs/history/performance-log.md,
// "Calibrating the gain"): the linear cost model behind the square root does not carry one gain
// across both regimes.
/// The gain [dimensionless]: 5, the smallest that keeps the auto step (the default) even.
constexpr double kSkinGain = 5.0;
/// The smallest skin [d_min], calibrated with the gain; the all-pairs reference checks that it
/// misses no contact (RebuildCriterion.SmallestSkinOfTheRateRuleMissesNoContact).
constexpr double kSkinMin = 0.005;
/// The largest skin [d_min]: where gain 8 ended at the auto step; not tuned further.
constexpr double kSkinMax = 0.4;
}  // namespace

double first_neighbor_skin(const Scene& scene) {
  const double s = kFirstSkin * std::sqrt(scene.time.dt / kFirstSkinDt);
  return std::clamp(s, kFirstSkin, kFirstSkinMax) * scene.d_min();
}

SkinRule skin_rule(const Scene& scene) {
  const double d = scene.d_min();
  return {kSkinGain, d, kSkinMin * d, kSkinMax * d};
}

std::unique_ptr<Engine> make_engine(const Scene& scene, Particles initial,
                                    std::vector<TextureSphere> texture, EngineChoice choice) {
  // General: every feature on, scalar grain loops (the oracle). Otherwise only what the scene uses.
  const bool general = choice == EngineChoice::General;
  const bool textured = general || !texture.empty();
  const bool friction = general || scene.material.friction > 0;
  const bool poly = general || scene.species.size() > 1;
  const SimdIsa isa = general ? SimdIsa::Scalar : simd_isa();
  if (scene.contact_model == ContactModel::Brilliantov) {
    const double a_n = scene_dissipation(scene);
    if (textured)
      return make_simulation<BrilliantovLaw, true>(scene, std::move(initial), std::move(texture), a_n, isa, friction, poly);
    return make_simulation<BrilliantovLaw, false>(scene, std::move(initial), std::move(texture), a_n, isa, friction, poly);
  }
  if (textured)
    return make_simulation<LiggghtsHertzLaw, true>(scene, std::move(initial), std::move(texture), 0.0, isa, friction, poly);
  return make_simulation<LiggghtsHertzLaw, false>(scene, std::move(initial), std::move(texture), 0.0, isa, friction, poly);
}

// ---------------------------------------------------------------------------- checkpoints
namespace {

// "FLOWCKP5": format 5 (format 2 - half-step velocities of the fused integrator, a header that
// describes the engine that wrote it - plus the contact touch flags and the cumulative contact
// onsets per species (format 3), plus the clock of a variable step and the interval's fastest
// approach speed (format 4), plus the skin the rate rule chose and the step of the last list
// build (format 5)). restore refuses a checkpoint of another shape. Formats 2 to 4 are refused by
// name: a run resumed from them would miss state, so the run restarts from t = 0 instead
// (sweep/run_driver.cpp restarts on an unusable checkpoint).
constexpr std::uint64_t kCheckpointMagic = 0x35'50'4b'43'57'4f'4c'46ull;
constexpr std::uint64_t kCheckpointMagicFormat2 = 0x32'50'4b'43'57'4f'4c'46ull;
constexpr std::uint64_t kCheckpointMagicFormat3 = 0x33'50'4b'43'57'4f'4c'46ull;
constexpr std::uint64_t kCheckpointMagicFormat4 = 0x34'50'4b'43'57'4f'4c'46ull;

struct CheckpointHeader {
  std::uint64_t particles;
  std::uint64_t texture_spheres;
  double skin;  // the current skin (format 5: chosen by the rate rule; before, fixed per scene)
  double dt;
  std::uint32_t variant;  // law, texture, friction, polydisperse bits
  std::uint32_t criterion;  // RebuildCriterion (0 = Absolute in checkpoints written before it)
  std::int64_t built_at;  // NeighborList::built_at (format 5)
};

std::uint32_t variant_bits(const EngineVariant& v) {
  return (v.law == ContactModel::Brilliantov ? 1u : 2u) | (v.texture ? 4u : 0u) | (v.friction ? 8u : 0u) |
         (v.polydisperse ? 16u : 0u);
}

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& i, T& v) {
  i.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!i) throw std::runtime_error("checkpoint truncated");
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put<std::uint64_t>(o, v.size());
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
/// Most elements of one checkpoint array [count]: 2^34, far above any run's grains or list
/// entries, so that a corrupt size fails here instead of allocating.
constexpr std::uint64_t kMaxCheckpointArray = 1ull << 34;
template <class T>
void get_vec(std::istream& i, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(i, n);
  if (n > kMaxCheckpointArray) throw std::runtime_error("checkpoint corrupt (array size)");
  v.resize(n);
  i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!i) throw std::runtime_error("checkpoint truncated");
}
// A component array is written interleaved (x0 y0 z0 x1 ...), as the std::vector<Vec3> it
// replaced: the checkpoint format does not depend on the memory layout.
void put_vec(std::ostream& o, const Vec3Array& a) { put_vec(o, a.to_vector()); }
void get_vec(std::istream& i, Vec3Array& a) {
  std::vector<Vec3> v;
  get_vec(i, v);
  a = Vec3Array::from_vector(v);
}

}  // namespace

namespace {

/// The particle arrays in checkpoint order (save and both restore paths use these two).
void put_particles(std::ostream& o, const Particles& p) {
  put_vec(o, p.x); put_vec(o, p.v); put_vec(o, p.omega); put_vec(o, p.f); put_vec(o, p.tau);
  put_vec(o, p.wall_spring); put_vec(o, p.radius); put_vec(o, p.mass); put_vec(o, p.inv_mass);
  put_vec(o, p.inv_inertia); put_vec(o, p.species); put_vec(o, p.id); put_vec(o, p.wall_touch);
}
void get_particles(std::istream& i, Particles& q) {
  get_vec(i, q.x); get_vec(i, q.v); get_vec(i, q.omega); get_vec(i, q.f); get_vec(i, q.tau);
  get_vec(i, q.wall_spring); get_vec(i, q.radius); get_vec(i, q.mass); get_vec(i, q.inv_mass);
  get_vec(i, q.inv_inertia); get_vec(i, q.species); get_vec(i, q.id); get_vec(i, q.wall_touch);
}
/// Reads the header and scalars in front of the particle arrays.
/// The variable-step clock and the interval's fastest approach (format 4).
struct ClockState {
  double max_approach = 0, t0 = 0;
  std::int64_t step0 = 0;
};

CheckpointHeader get_head(std::istream& in, std::int64_t& step, double& overlap, double& impulse, StepCounters& c,
                          ClockState& clock) {
  std::uint64_t magic = 0;
  get(in, magic);
  if (magic == kCheckpointMagicFormat2)
    throw std::runtime_error("engine checkpoint format 2 (written before contact-onset counting) is not "
                             "read by this pipeflow version");
  if (magic == kCheckpointMagicFormat3)
    throw std::runtime_error("engine checkpoint format 3 (written before the adaptive time step) is not "
                             "read by this pipeflow version");
  if (magic == kCheckpointMagicFormat4)
    throw std::runtime_error("engine checkpoint format 4 (written before the skin followed the displacement "
                             "rate) is not read by this pipeflow version");
  if (magic != kCheckpointMagic) throw std::runtime_error("not a checkpoint of this pipeflow version");
  CheckpointHeader head{};
  get(in, head);
  get(in, step);
  get(in, overlap);
  get(in, impulse);
  get(in, c);
  get(in, clock.max_approach);
  get(in, clock.t0);
  get(in, clock.step0);
  return head;
}

}  // namespace

void Engine::save(std::ostream& o) const {
  put(o, kCheckpointMagic);
  put(o, CheckpointHeader{p_.size(), texture_.size(), neighbors().skin(), dt_, variant_bits(variant()),
                           static_cast<std::uint32_t>(neighbors().criterion), neighbors().built_at});
  put(o, step_);
  put(o, max_overlap_ratio_);
  put(o, wall_impulse_z_);
  put(o, counters_);
  put(o, max_approach_speed_);
  put(o, t0_);
  put(o, step0_);
  put_particles(o, p_);
  const NeighborList& nl = neighbors();
  put_vec(o, nl.start); put_vec(o, nl.partner); put_vec(o, nl.spring);
  put_vec(o, nl.tstart); put_vec(o, nl.tpartner); put_vec(o, nl.tspring);
  put_vec(o, nl.x_at_build);
  put(o, nl.builds);
  put_vec(o, nl.touch); put_vec(o, nl.ttouch);
  put_vec(o, onsets_);
}

std::unique_ptr<Engine> restore_engine(const Scene& scene, std::istream& in) {
  // Read the particle arrays first to construct an engine of the right shape, then restore all.
  const auto start = in.tellg();
  std::int64_t step = 0;
  double overlap = 0, impulse = 0;
  StepCounters c;
  ClockState clock;
  get_head(in, step, overlap, impulse, c, clock);
  Particles q;
  get_particles(in, q);
  in.seekg(start);
  auto e = make_engine(scene, std::move(q), make_texture(scene));
  e->restore(in);
  return e;
}

void Engine::restore(std::istream& i) {
  ClockState clock;
  const CheckpointHeader head = get_head(i, step_, max_overlap_ratio_, wall_impulse_z_, counters_, clock);
  // A fixed step must be the scene's; an adaptive one is whatever the run had reached.
  const bool dt_ok = scene_.time.dt_adaptive ? head.dt > 0 && std::isfinite(head.dt) : head.dt == dt_;
  if (head.particles != p_.size() || head.texture_spheres != texture_.size() ||
      !neighbors().valid_skin(head.skin) || !dt_ok || head.variant != variant_bits(variant()))
    throw std::runtime_error("checkpoint was written by a different engine configuration");
  if (head.built_at < 0 || head.built_at > step_)  // a build lists the positions of a step already taken
    throw std::runtime_error("checkpoint is inconsistent (corrupt or from another scene)");
  if (!(clock.max_approach >= 0) || !std::isfinite(clock.t0) || clock.step0 < 0 || clock.step0 > step_)
    throw std::runtime_error("checkpoint is inconsistent (corrupt or from another scene)");
  if (head.criterion > static_cast<std::uint32_t>(RebuildCriterion::BulkRelativeTextured) ||
      (head.criterion == static_cast<std::uint32_t>(RebuildCriterion::BulkRelative) && !texture_.empty()))
    throw std::runtime_error("checkpoint names an unknown or invalid rebuild criterion");
  Particles q;
  get_particles(i, q);
  if (q.size() != p_.size()) throw std::runtime_error("checkpoint is for a different particle count");
  NeighborList& nl = neighbors();
  get_vec(i, nl.start); get_vec(i, nl.partner); get_vec(i, nl.spring);
  get_vec(i, nl.tstart); get_vec(i, nl.tpartner); get_vec(i, nl.tspring);
  get_vec(i, nl.x_at_build);
  get(i, nl.builds);
  get_vec(i, nl.touch); get_vec(i, nl.ttouch);
  std::vector<ContactOnsets> onsets;
  get_vec(i, onsets);
  // Consistency of what was read (a checksum guards the bytes; this guards the meaning).
  const std::size_t n = q.size();
  bool ok = q.v.size() == n && q.omega.size() == n && q.f.size() == n && q.tau.size() == n &&
            q.wall_spring.size() == n && q.radius.size() == n && q.mass.size() == n &&
            q.inv_mass.size() == n && q.inv_inertia.size() == n && q.species.size() == n &&
            q.id.size() == n && nl.start.size() == n + 1 && nl.tstart.size() == n + 1 &&
            nl.spring.size() == nl.partner.size() && nl.tspring.size() == nl.tpartner.size() &&
            nl.x_at_build.size() == n && nl.start[n] == nl.partner.size() && nl.tstart[n] == nl.tpartner.size() &&
            q.wall_touch.size() == n && nl.touch.size() == nl.partner.size() &&
            nl.ttouch.size() == nl.tpartner.size() && onsets.size() == scene_.species.size();
  for (std::size_t k = 0; ok && k < nl.partner.size(); ++k) ok = nl.partner[k] < n;
  for (std::size_t k = 0; ok && k < nl.tpartner.size(); ++k) ok = nl.tpartner[k] < texture_.size();
  for (std::size_t k = 0; ok && k < n; ++k) ok = q.id[k] < n && q.species[k] < scene_.species.size();
  if (!ok) throw std::runtime_error("checkpoint is inconsistent (corrupt or from another scene)");
  for (std::size_t k = 0; ok && k < n; ++k) ok = q.wall_touch[k] <= 1;
  for (std::size_t k = 0; ok && k < nl.touch.size(); ++k) ok = nl.touch[k] <= 1;
  for (std::size_t k = 0; ok && k < nl.ttouch.size(); ++k) ok = nl.ttouch[k] <= 1;
  for (std::size_t k = 0; ok && k < onsets.size(); ++k)
    ok = onsets[k].grain >= 0 && onsets[k].wall >= 0 && onsets[k].texture >= 0;
  if (!ok) throw std::runtime_error("checkpoint is inconsistent (corrupt or from another scene)");
  nl.criterion = static_cast<RebuildCriterion>(head.criterion);
  nl.set_skin(head.skin);  // and the cell grid the next build needs
  nl.built_at = head.built_at;
  onsets_ = std::move(onsets);
  p_ = std::move(q);
  dt_ = head.dt;
  max_approach_speed_ = clock.max_approach;
  t0_ = clock.t0;
  step0_ = clock.step0;
}

}  // namespace pipeflow
