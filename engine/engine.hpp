// The run-time interface of one simulation. The concrete Simulation<Law, Features> (simulation.hpp)
// is chosen once per run by make_engine(); everything outside the engine talks to this class.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "engine/neighbors.hpp"
#include "engine/particles.hpp"
#include "engine/scene.hpp"
#include "engine/simd.hpp"

namespace pipeflow {

/// Per-step diagnostics gathered inside the force loop.
struct StepCounters {
  std::int64_t pair_contacts = 0;
  std::int64_t wall_contacts = 0;
  std::int64_t texture_contacts = 0;
  double wall_force_z = 0;  ///< total force of cylinder + texture on the grains along z [N]
};

/// Contact onsets of the grains of one species since t = 0, by partner: a contact is counted
/// once, at the force evaluation that first finds it (overlap > 0 with the entry's touch flag 0),
/// however many steps, neighbour-list rebuilds, checkpoints and resumes it lasts.
struct ContactOnsets {
  std::int64_t grain = 0;    ///< with another grain (a pair onset counts once for each of the two)
  std::int64_t wall = 0;     ///< with the cylinder wall
  std::int64_t texture = 0;  ///< with a texture sphere
};

/// Which compile-time specialisation a run uses (reported in summaries).
struct EngineVariant {
  ContactModel law;
  bool texture, friction, polydisperse;
  std::string describe() const;
};

/// Below this many grains a run steps serially whatever its thread count: the chunks' hand-offs
/// would cost more than they share (measured: docs/performance.md, "Issue 16: threads inside a run").
inline constexpr std::size_t kParallelMinGrains = 4000;
/// The size from which a run uses its threads: kParallelMinGrains, or the environment's
/// PIPEFLOW_THREAD_MIN_GRAINS (a non-negative integer; 0 threads every run, as the
/// reproducibility scripts do). A bad value throws std::invalid_argument naming it (the CLI
/// exits 2 before any command runs). Read once.
std::size_t parallel_min_grains();
/// Chunks per thread of a threaded step (the chunking changes no bit; only the balance).
inline constexpr std::size_t kChunksPerThread = 1;

class Engine {
 public:
  virtual ~Engine() = default;
  /// Advances by `steps` velocity-Verlet steps.
  virtual void advance(std::int64_t steps) = 0;
  virtual EngineVariant variant() const = 0;
  /// Instruction set of the grain loops (engine/simd.hpp); every choice gives the same bits.
  SimdIsa simd() const { return simd_; }

  /// Grain state. Note: particles().v and .omega hold half-step values v_{n-1/2} (the fused
  /// integrator's state); use velocity() / angular_velocity() for values at the current time.
  const Particles& particles() const { return p_; }
  /// Velocity of slot i at the current time: v_{n-1/2} + dt/2 F_n/m [m/s].
  Vec3 velocity(std::size_t i) const { return p_.v[i] + (0.5 * dt_ * p_.inv_mass[i]) * p_.f[i]; }
  /// Angular velocity of slot i at the current time [rad/s].
  Vec3 angular_velocity(std::size_t i) const {
    return p_.omega[i] + (0.5 * dt_ * p_.inv_inertia[i]) * p_.tau[i];
  }
  const std::vector<TextureSphere>& texture() const { return texture_; }
  const Scene& scene() const { return scene_; }
  /// Simulated time [s]: t0 + (steps since the clock was set) dt; t0 = 0 until set_time_step.
  double time() const { return t0_ + static_cast<double>(step_ - step0_) * dt_; }
  std::int64_t step_count() const { return step_; }
  double dt() const { return dt_; }
  double dissipation() const { return a_n_; }
  const StepCounters& last_counters() const { return counters_; }
  /// Largest overlap / (smaller diameter of the pair) since the last reset_interval().
  double interval_max_overlap_ratio() const { return max_overlap_ratio_; }
  /// Fastest approach speed (overlap rate d(xi)/dt, > 0 approaching) of any contact of any kind
  /// since the last reset_interval() [m/s]; 0 when nothing touched.
  double interval_max_approach_speed() const { return max_approach_speed_; }
  /// Changes the time step to dt [s] from now on and sets the clock to t [s] (the caller's exact
  /// sample time, so that sample times do not accumulate rounding). Velocity Verlet with a
  /// variable step: the stored half-step velocities v_{n-1/2} are shifted to v_n - dt/2 a_n, so
  /// the next kick takes v to v_n + dt/2 a_n (the synchronised v_n is unchanged).
  void set_time_step(double dt, double t);
  /// Step count at the last set_time_step (0 before): where the current step's interval began.
  std::int64_t clock_step() const { return step0_; }
  /// Impulse of the wall (cylinder + texture) on the grains along z since the last reset [N s],
  /// summed exactly as the integrator applies it (dt/2 per half kick).
  double interval_wall_impulse_z() const { return wall_impulse_z_; }
  /// Cumulative contact onsets per species (index = species), since t = 0 (docs/physics.md).
  const std::vector<ContactOnsets>& contact_onsets() const { return onsets_; }
  void reset_interval() {
    max_overlap_ratio_ = 0;
    max_approach_speed_ = 0;
    wall_impulse_z_ = 0;
  }
  std::int64_t neighbor_builds() const;
  /// Contacts of each grain slot as of the last force evaluation: touching grains, the cylinder
  /// wall and texture spheres, from the touch flags the force loop keeps (for snapshots; reads
  /// only, so a run that asks for it keeps its bits).
  std::vector<std::uint32_t> contact_counts() const;
  /// Neighbour-list rebuild criterion of this run (neighbors.hpp). Default: BulkRelative when the
  /// wall has no texture, else BulkRelativeTextured. Setting BulkRelative on a textured wall throws
  /// std::invalid_argument. Absolute is the general path the bulk criterion is tested against.
  RebuildCriterion rebuild_criterion() const;
  void set_rebuild_criterion(RebuildCriterion c);
  /// The skin of the next neighbour-list build [m] and the rule that chooses the later ones.
  /// Default skin_rule(scene); SkinRule{} keeps the skin fixed (tests and benchmarks compare the
  /// two). Throws std::invalid_argument when the current skin lies outside the rule's bounds.
  double neighbor_skin() const;
  void set_skin_rule(const SkinRule& rule);

  /// Threads this run may step on from the next advance() on (1: serial). Above
  /// kParallelMinGrains grains the step is cut into chunks that the calling TBB arena's threads
  /// share; the results are the serial step's bits whatever the count (chunked_step.hpp). The caller chooses the arena: the scheduler's pool, or `simulate --threads`.
  /// min_grains: the size from which threads are used (tests pass 0 to thread small scenes).
  void set_threads(int threads, std::size_t min_grains = parallel_min_grains()) {
    threads_ = threads < 1 ? 1 : threads;
    min_parallel_grains_ = min_grains;
  }
  int threads() const { return threads_; }
  /// Threads the step actually uses: threads(), or 1 below the size threshold (and for no grains).
  int threads_used() const { return p_.size() > 0 && p_.size() >= min_parallel_grains_ ? threads_ : 1; }

  /// Bit-exact checkpoint of the full dynamic state (particles, histories, neighbour list).
  void save(std::ostream& out) const;
  void restore(std::istream& in);

 protected:
  Engine(Scene scene, Particles p, std::vector<TextureSphere> texture, double a_n, SimdIsa isa);
  Scene scene_;
  Particles p_;
  std::vector<TextureSphere> texture_;
  double dt_;
  double a_n_;
  std::int64_t step_ = 0;
  StepCounters counters_;
  double max_overlap_ratio_ = 0;
  double max_approach_speed_ = 0;
  double wall_impulse_z_ = 0;
  double t0_ = 0;           ///< clock of set_time_step [s]
  std::int64_t step0_ = 0;  ///< step count at set_time_step
  std::vector<ContactOnsets> onsets_;  ///< per species
  SimdIsa simd_;
  int threads_ = 1;
  std::size_t min_parallel_grains_ = parallel_min_grains();
  struct NeighborState;
  virtual class NeighborList& neighbors() = 0;
  virtual const class NeighborList& neighbors() const = 0;
};

/// Specialised: features the scene does not use are compiled out, and the grain loops use the
/// widest SIMD set of the CPU (simd_isa()). General: every feature on and scalar loops (the same
/// results, slower) - the baseline the specialisations are tested against.
enum class EngineChoice { Specialized, General };

/// Builds the engine for a scene from an initial state, choosing the template specialisation
/// (law, texture, friction, species count) once.
std::unique_ptr<Engine> make_engine(const Scene& scene, Particles initial,
                                    std::vector<TextureSphere> texture,
                                    EngineChoice choice = EngineChoice::Specialized);

/// Rebuilds an engine from a checkpoint written by Engine::save (bit-exact continuation).
std::unique_ptr<Engine> restore_engine(const Scene& scene, std::istream& checkpoint);

/// Verlet skin of the first neighbour-list build [m].
double first_neighbor_skin(const Scene& scene);
/// How the later builds choose their skins from the displacement rate (engine/neighbors.hpp).
SkinRule skin_rule(const Scene& scene);

}  // namespace pipeflow
