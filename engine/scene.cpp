#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/material.hpp"
#include "engine/types.hpp"

namespace pipeflow {

std::string to_string(ContactModel m) {
  return m == ContactModel::Brilliantov ? "brilliantov" : "liggghts-hertz";
}

std::string to_string(TextureKind k) {
  switch (k) {
    case TextureKind::None: return "none";
    case TextureKind::Helix: return "helix";
    case TextureKind::Rings: return "rings";
    case TextureKind::Random: return "random";
  }
  return "none";
}

double Scene::d_ref() const {
  double d = 0;
  for (const auto& s : species) d = std::max(d, s.diameter);
  return d;
}

double Scene::d_min() const {
  double d = species.empty() ? 0.0 : species[0].diameter;
  for (const auto& s : species) d = std::min(d, s.diameter);
  return d;
}

double Scene::texture_diameter() const {
  return pipe.texture.grain_diameter > 0 ? pipe.texture.grain_diameter : d_ref();
}

std::vector<std::int64_t> Scene::grain_counts() const {
  std::vector<std::int64_t> n;
  const double R = pipe_radius();
  const double pipe_volume = kPi * R * R * pipe.length;  // smooth pipe volume [m^3]
  for (const auto& s : species) {
    const double grain_volume = kPi * s.diameter * s.diameter * s.diameter / 6.0;
    n.push_back(std::llround(volume_fraction * s.volume_share * pipe_volume / grain_volume));
  }
  return n;
}

double Scene::rayleigh_time() const {
  // T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766)  [s], smallest over species.
  const double G = material.shear_modulus();
  const double nu = material.poisson_ratio;
  double t = 1e300;
  for (const auto& s : species)
    t = std::min(t, kPi * 0.5 * s.diameter * std::sqrt(s.density / G) / (0.1631 * nu + 0.8766));
  return t;
}

double Scene::velocity_scale() const {
  return time.impact_speed > 0 ? time.impact_speed : std::sqrt(kGravity * pipe_diameter());
}

double Scene::auto_time_step() const { return auto_time_step_at(velocity_scale(), time.sample_interval); }

double Scene::auto_time_step_at(double v_s, double interval) const {
  // The smallest species has the shortest grain-grain contact: t_c ~ (m/k)^{2/5} ~ d at fixed
  // material and speed. Equal pair: r_eff = r/2, m_eff = m/2.
  const Species* small = &species.front();
  for (const auto& x : species)
    if (x.diameter < small->diameter) small = &x;
  const double r = 0.5 * small->diameter;
  const double m = sphere_mass(r, small->density);
  const double t_c = hertz_contact_time(hertz_k(material, 0.5 * r), 0.5 * m, v_s);
  const double steps = contact_model == ContactModel::LiggghtsHertz ? kAutoStepsPerContactLiggghts
                                                                    : kAutoStepsPerContactBrilliantov;
  const double raw = std::min(t_c / steps, kAutoMaxDtOverRayleigh * rayleigh_time());
  if (!(interval >= raw)) return raw;  // invalid or tiny interval: validate reports it
  return interval / std::ceil(interval / raw);
}

double Scene::sample_spacing() const {
  if (time.dt_adaptive) return time.sample_interval;
  return static_cast<double>(sample_every_steps()) * time.dt;
}

std::int64_t Scene::total_steps() const { return std::llround(time.duration / time.dt); }
std::int64_t Scene::sample_every_steps() const {
  return std::max<std::int64_t>(1, std::llround(time.sample_interval / time.dt));
}

namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

/// Largest number of grains, of texture spheres and of grain-sized neighbour cells
/// ((D/d_ref)^2 (L/d_ref)) a scene may ask for. Beyond it a run cannot fit in memory (about
/// 0.5 kB per grain) and the engine's 32-bit indices and int cell counts overflow.
constexpr double kMaxObjects = 1e8;

/// The texture sphere diameter is usable for counting (positive, finite).
bool dg_ok(const Scene& s) { return s.texture_diameter() > 0 && std::isfinite(s.texture_diameter()); }

Texture parse_texture(ObjectReader& r) {
  Texture t;
  std::string kind = r.string("kind", "none");
  if (kind == "none") t.kind = TextureKind::None;
  else if (kind == "helix") t.kind = TextureKind::Helix;
  else if (kind == "rings") t.kind = TextureKind::Rings;
  else if (kind == "random") t.kind = TextureKind::Random;
  else r.issue("kind", "unknown texture kind (expected none, helix, rings or random)");

  // Only the keys meaningful for the kind are accepted, so a misplaced key is reported.
  if (t.kind == TextureKind::Helix || t.kind == TextureKind::Rings)
    t.pitch = r.number("pitch", t.pitch);
  if (t.kind == TextureKind::Helix) {
    // Range-check before narrowing to int: 4294967297 would otherwise silently become 1.
    const std::int64_t starts = r.integer("starts", 1);
    if (starts > 1000000) r.issue("starts", "must be at most 1000000");
    t.starts = static_cast<int>(std::clamp<std::int64_t>(starts, -1, 1000000));
  }
  if (t.kind != TextureKind::None) t.grain_diameter = r.number("grain_diameter", 0.0);
  if (t.kind == TextureKind::Random) {
    t.count = r.integer("count", 0);
    t.coverage = r.number("coverage", 0.0);
    const std::int64_t seed = r.integer("seed", 1);
    if (seed < 0) r.issue("seed", "must be a non-negative integer");
    t.seed = static_cast<std::uint64_t>(seed);
    if (r.has("count") == r.has("coverage"))
      r.issue(r.has("count") ? "coverage" : "count",
              "a random texture needs exactly one of \"count\" and \"coverage\"");
  }
  r.finish();
  return t;
}

}  // namespace

namespace {

/// `species`: the array of species objects (left as the default one species when absent).
void read_species(ObjectReader& top, std::vector<InputIssue>& issues, Scene& s) {
  const Json* sp = top.raw("species");
  if (!sp) return;
  if (!sp->is_array()) {
    top.issue("species", "must be an array of species objects");
    return;
  }
  s.species.clear();
  for (std::size_t i = 0; i < sp->size(); ++i) {
    ObjectReader r(&(*sp)[i], top.child_path("species") + "[" + std::to_string(i) + "]", issues);
    Species x;
    x.diameter = r.number("diameter", x.diameter);
    x.density = r.number("density", x.density);
    x.volume_share = r.number("volume_share", sp->size() == 1 ? 1.0 : -1.0);
    if (!r.has("volume_share") && sp->size() > 1) r.issue("volume_share", "required when there is more than one species");
    r.finish();
    s.species.push_back(x);
  }
}

/// `time`: the step (a number, "auto" or "adaptive"), the impact speed of the automatic step,
/// duration, transient and sampling.
void read_time(ObjectReader& top, std::vector<InputIssue>& issues, TimeSettings& t) {
  ObjectReader r(top.raw("time"), top.child_path("time"), issues);
  if (const Json* dt = r.raw("dt"); dt && dt->is_string()) {
    if (dt->get<std::string>() == "auto") t.dt_auto = true;
    else if (dt->get<std::string>() == "adaptive") t.dt_auto = t.dt_adaptive = true;
    else r.issue_value("dt", *dt, "must be a time step in s, \"auto\" or \"adaptive\"");
  } else {
    t.dt = r.number("dt", t.dt);
  }
  if (const Json* v = r.raw("impact_speed")) {
    if (!t.dt_auto)
      r.issue("impact_speed",
              "applies only with \"dt\": \"auto\" or \"adaptive\" (the speed the automatic step resolves)");
    else if (!v->is_number() || !(v->get<double>() > 0 && v->get<double>() <= 1e3))
      r.issue_value("impact_speed", *v, "must be an impact speed in (0, 1000] m/s");
    else
      t.impact_speed = v->get<double>();
  }
  t.duration = r.number("duration", t.duration);
  t.transient = r.number("transient", std::min(t.transient, 0.25 * t.duration));
  t.sample_interval = r.number("sample_interval", t.sample_interval);
  r.finish();
}
}  // namespace

Scene scene_from_json(const Json& j, const std::string& prefix) {
  std::vector<InputIssue> issues;
  Scene s;
  ObjectReader top(&j, prefix, issues);

  std::string model = top.string("contact_model", "brilliantov");
  if (model == "brilliantov") s.contact_model = ContactModel::Brilliantov;
  else if (model == "liggghts-hertz") s.contact_model = ContactModel::LiggghtsHertz;
  else top.issue("contact_model", "unknown contact model (expected brilliantov or liggghts-hertz)");

  {
    ObjectReader r(top.raw("material"), top.child_path("material"), issues);
    auto& m = s.material;
    m.young_modulus = r.number("young_modulus", m.young_modulus);
    m.poisson_ratio = r.number("poisson_ratio", m.poisson_ratio);
    m.friction = r.number("friction", m.friction);
    m.restitution = r.number("restitution", m.restitution);
    m.restitution_speed = r.number("restitution_speed", m.restitution_speed);
    r.finish();
  }
  read_species(top, issues, s);
  s.volume_fraction = top.number("volume_fraction", s.volume_fraction);
  {
    ObjectReader r(top.raw("pipe"), top.child_path("pipe"), issues);
    s.pipe.length = r.number("length", s.pipe.length);
    s.pipe.aspect_ratio = r.number("aspect_ratio", s.pipe.aspect_ratio);
    ObjectReader t(r.raw("texture"), r.child_path("texture"), issues);
    s.pipe.texture = parse_texture(t);
    r.finish();
  }
  {
    ObjectReader r(top.raw("initial"), top.child_path("initial"), issues);
    s.initial.radial_speed = r.number("radial_speed", s.initial.radial_speed);
    std::int64_t seed = r.integer("seed", 1);
    if (seed < 0) r.issue("seed", "must be a non-negative integer");
    s.initial.seed = static_cast<std::uint64_t>(seed);
    r.finish();
  }
  read_time(top, issues, s.time);
  {
    ObjectReader r(top.raw("stop"), top.child_path("stop"), issues);
    s.stop.flux_stderr = r.number("flux_stderr", s.stop.flux_stderr);
    s.stop.jam_time = r.number("jam_time", s.stop.jam_time);
    s.stop.jam_flux = r.number("jam_flux", s.stop.jam_flux);
    r.finish();
  }
  {
    ObjectReader r(top.raw("output"), top.child_path("output"), issues);
    const std::int64_t every = r.integer("vtk_every", 0);
    if (every < 0) r.issue("vtk_every", "must be a whole number of steps >= 0 (0: no snapshots)");
    s.output.vtk_every = std::max<std::int64_t>(every, 0);
    r.finish();
  }
  top.finish();
  if (issues.empty() && s.time.dt_auto) {
    // Resolved only from valid inputs; a non-finite result is reported by validate_scene.
    const double dt = s.auto_time_step();
    s.time.dt = dt > 0 && std::isfinite(dt) ? dt : 0.0;
  }
  if (issues.empty()) validate_scene(s, issues, prefix);
  if (!issues.empty()) throw InputError(std::move(issues));
  return s;
}

// A flat list of checks, one per line, in the order of docs/scene.md (long on purpose: each line
// is one field's rule, with its unit in the message).
namespace {

/// Where validate_scene's checks report: each issue names the field under `prefix`.
struct SceneIssues {
  std::vector<InputIssue>& issues;
  const std::string& prefix;
  std::string at(const std::string& p) const { return prefix.empty() ? p : prefix + "." + p; }
  void bad(const std::string& p, double v, const std::string& msg) const { issues.push_back({at(p), num(v), msg}); }
};

/// Material, species, volume fraction and pipe, each on its own.
void check_inputs(const Scene& s, const SceneIssues& r) {
  const auto& m = s.material;
  if (!(m.young_modulus > 0)) r.bad("material.young_modulus", m.young_modulus, "must be > 0 Pa");
  if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5))
    r.bad("material.poisson_ratio", m.poisson_ratio, "must lie in (-1, 0.5)");
  if (!(m.friction >= 0)) r.bad("material.friction", m.friction, "must be >= 0");
  if (!(m.restitution > 0 && m.restitution <= 1))
    r.bad("material.restitution", m.restitution, "must lie in (0, 1]");
  if (!(m.restitution_speed > 0))
    r.bad("material.restitution_speed", m.restitution_speed, "must be > 0 m/s");

  if (s.species.empty()) r.issues.push_back({r.at("species"), "[]", "needs at least one species"});
  double share_sum = 0;
  for (std::size_t i = 0; i < s.species.size(); ++i) {
    const auto& x = s.species[i];
    const std::string p = "species[" + std::to_string(i) + "].";
    if (!(x.diameter > 0)) r.bad(p + "diameter", x.diameter, "must be > 0 m");
    if (!(x.density > 0)) r.bad(p + "density", x.density, "must be > 0 kg/m^3");
    if (!(x.volume_share > 0 && x.volume_share <= 1))
      r.bad(p + "volume_share", x.volume_share, "must lie in (0, 1]");
    share_sum += x.volume_share;
  }
  if (!s.species.empty() && std::fabs(share_sum - 1.0) > 1e-9)
    r.issues.push_back({r.at("species"), num(share_sum), "volume shares must sum to 1"});
  if (!(s.volume_fraction > 0 && s.volume_fraction < 0.64))
    r.bad("volume_fraction", s.volume_fraction,
        "must lie in (0, 0.64): 0.64 is random close packing");

  const auto& p = s.pipe;
  if (!(p.length > 0)) r.bad("pipe.length", p.length, "must be > 0 m");
  if (!(p.aspect_ratio >= 1))
    r.bad("pipe.aspect_ratio", p.aspect_ratio, "must be at least 1 (D/d below 1 cannot hold a grain)");
}

/// The pipe against its grains: periodic images, and grain counts a computer can hold.
void check_sizes(const Scene& s, const SceneIssues& r) {
  const auto& p = s.pipe;
  const double d_big = std::max(s.d_ref(), p.texture.kind == TextureKind::None ? 0.0 : s.texture_diameter());
  if (p.length < 4 * d_big)
    r.bad("pipe.length", p.length,
        "must be at least 4 diameters of the largest grain or texture sphere (" + num(4 * d_big) +
            " m), so that no contact reaches a periodic image");
  // Sizes are judged in floating point first: the integer counts of grain_counts() overflow (and
  // their sum is undefined behaviour) for absurd sizes, e.g. 1e-100 m grains.
  const double cells = p.aspect_ratio * p.aspect_ratio * (p.length / s.d_ref());
  if (!(cells <= kMaxObjects))
    r.issues.push_back({r.at("pipe"), "(D/d = " + num(p.aspect_ratio) + ", L/d = " + num(p.length / s.d_ref()) + ")",
                      "absurdly large in grain diameters: (D/d)^2 (L/d) = " + num(cells) +
                          " grain-sized cells, more than " + num(kMaxObjects)});
  double grains = 0;
  {
    const double R0 = s.pipe_radius();
    for (const auto& x : s.species)
      grains += s.volume_fraction * x.volume_share * (kPi * R0 * R0 * p.length) /
                (kPi * x.diameter * x.diameter * x.diameter / 6.0);
  }
  if (!(grains <= kMaxObjects)) {
    r.bad("volume_fraction", s.volume_fraction,
        std::isfinite(grains) ? "absurd: gives " + num(grains) + " grains in this pipe, more than " + num(kMaxObjects)
                              : std::string("absurd: the grain count is beyond floating-point range (grain or pipe size)"));
  } else {
    std::int64_t total = 0;
    for (auto n : s.grain_counts()) total += n;
    if (total < 1) r.bad("volume_fraction", s.volume_fraction, "gives no grain at all in this pipe");
  }
}

/// The texture: its grains, pitch, strands and sphere count.
void check_texture(const Scene& s, const SceneIssues& r) {
  const auto& p = s.pipe;
  const auto& t = p.texture;
  const double R = s.pipe_radius();
  if (t.kind != TextureKind::None) {
    const double dg = s.texture_diameter();
    if (!(t.grain_diameter >= 0) || (t.grain_diameter > 0 && t.grain_diameter < 0.1 * s.d_min()))
      r.bad("pipe.texture.grain_diameter", t.grain_diameter, "must be at least 0.1 grain diameters (0 or absent: d_ref)");
    else if (dg >= R)
      r.bad("pipe.texture.grain_diameter", dg,
          "texture grains too large for the pipe: must be smaller than the pipe radius " + num(R) + " m");
  }
  if (t.kind == TextureKind::Helix || t.kind == TextureKind::Rings) {
    if (!(t.pitch > 0)) {
      r.bad("pipe.texture.pitch", t.pitch, "must be > 0 m");
    } else {
      const double turns = p.length / t.pitch;
      if (std::fabs(turns - std::round(turns)) > 1e-9 * std::max(1.0, turns))
        r.issues.push_back({r.at("pipe.texture.pitch"), num(t.pitch),
                          "the texture must be periodic in the pipe: pipe.length / pitch = " +
                              num(p.length) + " / " + num(t.pitch) + " = " + num(turns) +
                              " is not a whole number"});
      else if (t.pitch > p.length)
        r.bad("pipe.texture.pitch", t.pitch, "must not exceed the pipe length " + num(p.length) + " m");
      else if (t.kind == TextureKind::Rings && t.pitch < s.texture_diameter())
        r.bad("pipe.texture.pitch", t.pitch, "rings closer than one texture grain diameter overlap");
      else if (t.kind == TextureKind::Helix && t.starts >= 1) {
        // Neighbouring strands (of one start a pitch apart, of `starts` starts pitch/starts apart
        // along z) lie (pitch/starts) cos(alpha) apart on the wall, alpha the helix angle; closer
        // than one texture grain diameter they overlap, as rings would. This also bounds `starts`
        // (each start adds L/pitch turns of spheres).
        const double circumference = 2 * kPi * R;
        const double gap = t.pitch / t.starts * circumference /
                           std::sqrt(circumference * circumference + t.pitch * t.pitch);
        if (gap < s.texture_diameter())
          r.bad(t.starts > 1 ? "pipe.texture.starts" : "pipe.texture.pitch", t.starts > 1 ? t.starts : t.pitch,
              "helix strands " + num(gap) + " m apart, closer than one texture grain diameter (" +
                  num(s.texture_diameter()) + " m): they overlap");
      }
    }
  }
  if (t.kind == TextureKind::Helix && t.starts < 1)
    r.bad("pipe.texture.starts", t.starts, "must be at least 1");
  if (t.kind == TextureKind::Random) {
    if (t.count < 0) r.bad("pipe.texture.count", static_cast<double>(t.count), "must be >= 0");
    if (t.coverage < 0 || t.coverage > 0.5)
      r.bad("pipe.texture.coverage", t.coverage, "must lie in [0, 0.5] (random non-overlapping placement)");
    // The same limit for "count": more spheres than fit made make_texture try 1000 x count
    // placements (a hang for count = 1e8) before giving up.
    const double dg = s.texture_diameter();
    const double count_coverage = static_cast<double>(t.count) * dg * dg / (4 * s.pipe_diameter() * p.length);
    if (t.count > 0 && count_coverage > 0.5)
      r.bad("pipe.texture.count", static_cast<double>(t.count),
          "more spheres than fit: their coverage N pi (d_g/2)^2 / (pi D L) = " + num(count_coverage) +
              " exceeds 0.5 (random non-overlapping placement)");
  }

  if (t.kind != TextureKind::None && dg_ok(s)) {
    // Texture spheres, counted as make_texture() will (in floating point): bounded like the grains.
    const double C = 2 * kPi * R, dg = s.texture_diameter();
    double spheres = 0;
    if (t.kind == TextureKind::Helix && t.pitch > 0)
      spheres = std::max(1, t.starts) *
                std::max(1.0, std::round(std::round(p.length / t.pitch) * std::sqrt(C * C + t.pitch * t.pitch) / dg));
    else if (t.kind == TextureKind::Rings && t.pitch > 0)
      spheres = std::round(p.length / t.pitch) * std::floor(C / dg);
    else if (t.kind == TextureKind::Random)
      spheres = t.count > 0 ? static_cast<double>(t.count) : t.coverage * C * p.length / (kPi * 0.25 * dg * dg);
    if (!(spheres <= kMaxObjects))
      r.issues.push_back({r.at("pipe.texture"), num(spheres) + " spheres",
                        "absurd: more than " + num(kMaxObjects) + " texture spheres"});
  }

}

/// The initial speed, the time step against the stiffness, and the stop rules.
void check_time_and_stop(const Scene& s, const SceneIssues& r) {
  if (!(s.initial.radial_speed >= 0))
    r.bad("initial.radial_speed", s.initial.radial_speed, "must be >= 0 m/s");

  const auto& ti = s.time;
  const double tr = s.rayleigh_time();
  if (!(ti.dt > 0)) {
    r.bad("time.dt", ti.dt, "must be > 0 s");
  } else if (ti.dt > kMaxDtOverRayleigh * tr) {
    r.bad("time.dt", ti.dt,
        "time step too large for this stiffness: the stability limit is " + num(kMaxDtOverRayleigh) +
            " x the Rayleigh time T_R = " + num(tr) + " s, i.e. dt <= " + num(kMaxDtOverRayleigh * tr) +
            " s (dt / T_R = " + num(ti.dt / tr) + ")");
  }
  if (!(ti.duration > 0)) r.bad("time.duration", ti.duration, "must be > 0 s");
  else if (ti.dt > 0 && ti.duration / ti.dt > 1e11)
    r.bad("time.duration", ti.duration, "absurd: more than 1e11 time steps");
  if (!(ti.transient >= 0 && ti.transient < ti.duration))
    r.bad("time.transient", ti.transient, "must lie in [0, duration)");
  if (!(ti.sample_interval >= ti.dt && ti.sample_interval <= ti.duration))
    r.bad("time.sample_interval", ti.sample_interval, "must lie in [dt, duration]");
  if (!(s.stop.flux_stderr >= 0)) r.bad("stop.flux_stderr", s.stop.flux_stderr, "must be >= 0 kg/s (0: off)");
  if (!(s.stop.jam_time >= 0)) r.bad("stop.jam_time", s.stop.jam_time, "must be >= 0 s (0: off)");
  if (!(s.stop.jam_flux >= 0)) r.bad("stop.jam_flux", s.stop.jam_flux, "must be >= 0 kg/s");
}

}  // namespace

void validate_scene(const Scene& s, std::vector<InputIssue>& issues, const std::string& prefix) {
  const SceneIssues r{issues, prefix};
  check_inputs(s, r);
  if (!issues.empty()) return;  // the checks below need sane sizes
  check_sizes(s, r);
  check_texture(s, r);
  check_time_and_stop(s, r);
}

Json scene_to_json(const Scene& s) {
  Json j;
  j["contact_model"] = to_string(s.contact_model);
  const auto& m = s.material;
  j["material"] = {{"young_modulus", m.young_modulus}, {"poisson_ratio", m.poisson_ratio},
                   {"friction", m.friction}, {"restitution", m.restitution},
                   {"restitution_speed", m.restitution_speed}};
  j["species"] = Json::array();
  for (const auto& x : s.species)
    j["species"].push_back(
        {{"diameter", x.diameter}, {"density", x.density}, {"volume_share", x.volume_share}});
  j["volume_fraction"] = s.volume_fraction;
  Json tex = {{"kind", to_string(s.pipe.texture.kind)}};
  const auto& t = s.pipe.texture;
  if (t.kind == TextureKind::Helix || t.kind == TextureKind::Rings) tex["pitch"] = t.pitch;
  if (t.kind == TextureKind::Helix) tex["starts"] = t.starts;
  if (t.kind != TextureKind::None) tex["grain_diameter"] = s.texture_diameter();
  if (t.kind == TextureKind::Random) {
    if (t.count > 0) tex["count"] = t.count;
    else tex["coverage"] = t.coverage;
    tex["seed"] = t.seed;
  }
  j["pipe"] = {{"length", s.pipe.length}, {"aspect_ratio", s.pipe.aspect_ratio}, {"texture", tex}};
  j["initial"] = {{"radial_speed", s.initial.radial_speed}, {"seed", s.initial.seed}};
  j["time"] = {{"dt", s.time.dt}, {"duration", s.time.duration}, {"transient", s.time.transient},
               {"sample_interval", s.time.sample_interval}};
  if (s.time.dt_adaptive) {
    // Stored as asked: the step of each interval is resolved while the run goes.
    j["time"]["dt"] = "adaptive";
    if (s.time.impact_speed > 0) j["time"]["impact_speed"] = s.time.impact_speed;
  }
  j["stop"] = {{"flux_stderr", s.stop.flux_stderr}, {"jam_time", s.stop.jam_time}, {"jam_flux", s.stop.jam_flux}};
  // Only when asked for: a scene without snapshots keeps the canonical text, hence the run id, it
  // had before the key existed.
  if (s.output.vtk_every > 0) j["output"] = {{"vtk_every", s.output.vtk_every}};
  return j;
}

void apply_assignment(Json& doc, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError({{"--set", assignment, "expected KEY=VALUE with a dotted key"}});
  std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  Json value;
  try {
    // parse_json_text, not Json::parse: the latter let a number beyond double range (1e400)
    // escape as an out_of_range exception (exit 1, no field named), and has no nesting limit.
    value = parse_json_text(text, "--set");
  } catch (const InputError&) {
    value = text;
  }
  if (key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos)
    throw InputError({{"--set", assignment, "empty component in key"}});
  set_json_path(doc, key, value);
}

Scene load_scene(const std::string& path, const std::vector<std::string>& assignments) {
  Json doc = path.empty() ? Json::object() : parse_json_file(path);
  for (const auto& a : assignments) apply_assignment(doc, a);
  return scene_from_json(doc);
}

}  // namespace pipeflow
