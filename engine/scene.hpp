// The scene: every parameter of one run, parsed, defaulted and validated. It is the single source
// of truth for a run; the defaults are the paper's Table I where it gives a value.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/json_reader.hpp"

namespace pipeflow {

enum class ContactModel { Brilliantov, LiggghtsHertz };
enum class TextureKind { None, Helix, Rings, Random };

std::string to_string(ContactModel m);
std::string to_string(TextureKind k);

struct Material {
  double young_modulus = 1e8;      ///< Y [Pa] (Table I)
  double poisson_ratio = 0.24;     ///< nu [-] (Table I)
  double friction = 0.5;           ///< Coulomb mu [-], particle-particle and particle-wall (Table I)
  double restitution = 0.5;        ///< e [-] (Table I); brilliantov: at restitution_speed
  double restitution_speed = 0.15; ///< impact speed [m/s] at which e holds (brilliantov only), ~sqrt(g d)
  double shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

struct Species {
  double diameter = 0.0024;  ///< d [m] (Table I)
  double density = 2650.0;   ///< rho_p [kg/m^3] (Table I)
  double volume_share = 1.0; ///< share of the solid volume [-]; shares sum to 1
};

struct Texture {
  TextureKind kind = TextureKind::None;
  double pitch = 0.05;          ///< helix pitch / ring spacing lambda [m]
  int starts = 1;               ///< helix starts
  double grain_diameter = 0.0;  ///< texture sphere diameter [m]; 0 in the struct means d_ref
  std::int64_t count = 0;       ///< random: number of spheres (or 0 if coverage is used)
  double coverage = 0.0;        ///< random: covered wall fraction N pi (d_g/2)^2 / (pi D L)
  std::uint64_t seed = 1;       ///< random: placement seed (independent of initial.seed)
};

struct Pipe {
  double length = 1.0;        ///< L [m], periodic along z
  double aspect_ratio = 5.0;  ///< D / d_ref [-]
  Texture texture;
};

struct Initial {
  double radial_speed = 0.014;  ///< v_t [m/s]: v_x, v_y uniform in [-v_t, v_t]
  std::uint64_t seed = 1;
};

struct TimeSettings {
  double dt = 5e-7;              ///< time step [s] (Table I); resolved from the rule when dt_auto
  bool dt_auto = false;          ///< "dt": "auto" in the scene (see Scene::auto_time_step)
  /// "dt": "adaptive": dt_auto's rule applied again at every sample, at the fastest approach
  /// speed of the interval just ended (sweep/scene_run.cpp, docs/physics.md "Adaptive step");
  /// time.dt holds the first interval's step. Implies dt_auto.
  bool dt_adaptive = false;
  /// "dt": "auto" / "adaptive" only: the impact speed the step is to resolve [m/s]; 0 = sqrt(g D)
  /// (the rule's default velocity scale). With "auto" it is consumed when dt is resolved and not
  /// part of the stored scene; with "adaptive" it is the floor of the design speed and stored.
  double impact_speed = 0;
  double duration = 2.0;         ///< simulated time [s]
  double transient = 0.5;        ///< start of the averaging window [s]
  double sample_interval = 1e-3; ///< observable sampling interval [s]
};

/// Early stop of a run (both off by default): when the mean flux has converged, or the pipe jammed.
struct StopSettings {
  double flux_stderr = 0;  ///< stop once the batch-means standard error of the mean flux over
                           ///< [transient, t] is at most this [kg/s] (0: off)
  double jam_time = 0;     ///< stop once |q| <= jam_flux for this long [s] (0: off)
  double jam_flux = 1e-6;  ///< flux below which the pipe counts as jammed [kg/s]
};

/// What a run writes besides its results. Not physics: reading it never changes a result, and its
/// default is left out of the canonical scene (scene_to_json), so run ids of scenes without it stay.
struct OutputSettings {
  std::int64_t vtk_every = 0;  ///< a ParaView snapshot of the grains every this many steps (0: none)
};

struct Scene {
  ContactModel contact_model = ContactModel::Brilliantov;
  Material material;
  std::vector<Species> species{Species{}};
  double volume_fraction = 0.2;
  Pipe pipe;
  Initial initial;
  TimeSettings time;
  StopSettings stop;
  OutputSettings output;

  double d_ref() const;            ///< largest species diameter [m]
  double d_min() const;            ///< smallest species diameter [m]
  double pipe_diameter() const { return pipe.aspect_ratio * d_ref(); }
  double pipe_radius() const { return 0.5 * pipe_diameter(); }
  double texture_diameter() const;
  /// Number of grains of each species: round(phi * share * pi R^2 L / (pi d^3 / 6)).
  std::vector<std::int64_t> grain_counts() const;
  /// Rayleigh time of the softest-smallest species [s] (LIGGGHTS check/timestep/gran formula).
  double rayleigh_time() const;
  /// The "dt": "auto" rule [s]: the elastic Hertz contact time of two grains of the smallest
  /// species at the velocity scale v_s = sqrt(g D) (or time.impact_speed when given), divided by
  /// kAutoStepsPerContact* of the
  /// contact law, capped at
  /// kAutoMaxDtOverRayleigh T_R, then shortened so that sample_interval is a whole number of steps.
  double auto_time_step() const;
  /// The same rule at impact speed v [m/s] for an interval of length `interval` [s]: the raw step
  /// t_c(v) / steps (capped), shortened so that `interval` is a whole number of steps.
  double auto_time_step_at(double v, double interval) const;
  /// The rule's velocity scale v_s [m/s]: time.impact_speed when given, else sqrt(g D).
  double velocity_scale() const;
  /// Spacing of the stored samples [s]: sample_every_steps() dt, or sample_interval when adaptive.
  double sample_spacing() const;
  std::int64_t total_steps() const;
  std::int64_t sample_every_steps() const;
};

/// Largest dt accepted, as a fraction of the Rayleigh time.
inline constexpr double kMaxDtOverRayleigh = 0.3;
/// "dt": "auto": steps per elastic Hertz contact at the velocity scale, per contact law, and the
/// stability cap. liggghts-hertz needs about twice the steps of brilliantov for the same
/// restitution error (contact reference notes §1d, docs/validation.md: 41.6 against 19.3 steps
/// for 1 %); the measured flux error of both choices is in docs/performance.md, "Time step
/// against error".
inline constexpr double kAutoStepsPerContactBrilliantov = 14.0;
inline constexpr double kAutoStepsPerContactLiggghts = 28.0;
inline constexpr double kAutoMaxDtOverRayleigh = 0.25;
/// "dt": "adaptive": the design speed of the next interval's step is this multiple of the fastest
/// approach speed measured in the interval just ended (never below the velocity scale). t_c ~ v^-1/5,
/// so the margin costs 2^0.2 = 1.15x the steps and absorbs impacts up to twice as fast as any seen.
inline constexpr double kAdaptiveSpeedMargin = 2.0;

/// Parses and validates a scene; throws InputError listing every problem (paths like
/// "pipe.texture.pitch"). `prefix` is prepended to every path (e.g. "base").
Scene scene_from_json(const Json& j, const std::string& prefix = "");
/// Fully defaulted JSON form of a scene (keys as in the scene file).
Json scene_to_json(const Scene& s);
/// Physical validity checks beyond types (already run by scene_from_json).
void validate_scene(const Scene& s, std::vector<InputIssue>& issues, const std::string& prefix = "");

/// Applies "a.b.c=value" to a JSON document (value parsed as JSON, else taken as a string).
void apply_assignment(Json& doc, const std::string& assignment);

/// Loads a scene file (the defaults when `path` is empty), applies "a.b=value" assignments
/// (`--set`), and validates it; throws InputError naming every bad field.
Scene load_scene(const std::string& path, const std::vector<std::string>& assignments);

}  // namespace pipeflow
