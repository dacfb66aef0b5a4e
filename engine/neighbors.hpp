// Neighbour search shaped for a long thin periodic pipe: a cell grid over the pipe's bounding box
// (periodic along z), a Verlet list with skin in CSR form, contact history kept beside the list
// entries and carried across rebuilds by permanent particle id. Texture spheres are binned
// along z once and never re-binned.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/particles.hpp"

namespace pipeflow {

/// When the Verlet list is rebuilt (chosen once per run; the test itself is RebuildCheck below).
enum class RebuildCriterion : std::uint32_t {
  /// Some grain moved more than skin/2 since the last build (valid for any wall).
  Absolute = 0,
  /// Some grain moved more than skin/2 relative to a uniform shift of the whole column along z
  /// (the bulk). Valid only when nothing is listed against a fixed body (no wall texture): a
  /// uniform shift changes no pair distance, and the smooth cylinder depends on r only.
  BulkRelative = 1,
  /// Textured walls: grain pairs as BulkRelative, and the texture list by each grain's absolute
  /// motion against the full skin (a texture sphere does not move, so a grain alone may use the
  /// whole skin before an unlisted sphere can touch it; two moving grains share it, skin/2 each).
  BulkRelativeTextured = 2,
};

/// How the skin of the next build follows the last build's displacement rate. A build lasts
/// n = s / (2 u) steps when its skin s is used up at u metres per step (the rebuild criterion
/// fires at s/2), and each step scans the list entries within the cut-off 2 r + s. With the
/// entries growing as E0 + e1 s, the cost per step a (E0 + e1 s) + B 2u / s is least at
/// s* = sqrt(2 B u / (a e1)) = gain sqrt(u d_min): the optimum goes as the square root of the
/// rate. u = s_old / (2 n) is read off the build that just ended (n steps after it), so the rule
/// needs no clock and gives the same skins at any thread count, and after a resume.
struct SkinRule {
  double gain = 0;  ///< the gain of s* = gain sqrt(u d) [dimensionless]; 0 keeps the skin fixed
  double d = 0;     ///< smallest grain diameter [m]
  double min = 0;   ///< smallest skin [m]
  double max = 0;   ///< largest skin [m]
  /// The skin for the build after one that used `skin` [m] for `steps` steps: the rule's value,
  /// or `skin` itself while that value lies within a factor kHold of it.
  double next(double skin, std::int64_t steps) const;
  static constexpr double kHold = 1.2;
};

struct NeighborSettings {
  double pipe_radius;   ///< R [m]
  double length;        ///< L [m]
  double max_radius;    ///< largest grain radius [m]
  double skin;          ///< Verlet skin of the first build [m]
  SkinRule rule{};      ///< the later builds' skins (default: the first one's)
};

class NeighborList {
 public:
  void configure(const NeighborSettings& s, const std::vector<TextureSphere>& texture);

  /// Sorts the particles by cell (permuting `p`), rebuilds the pair and texture lists, and
  /// carries every contact (touch flag set) and every non-zero tangential history over to the
  /// new entries: a contact that persists across a rebuild stays one contact.
  void build(Particles& p);
  /// The same, with the per-grain passes (cells, reordering, pair and texture lists, histories
  /// carried over) cut into `blocks` ranges run on the calling TBB arena (engine/parallel.hpp):
  /// each block lists its own grains, and the blocks' lists are joined in block order, so the
  /// lists are the serial build's, whatever `blocks` is. Gathering the old histories and the
  /// counting sort itself stay serial.
  void build(Particles& p, std::size_t blocks);
  /// A build when the rebuild criterion fires at step `now` (positions after `now` drifts): the
  /// skin chosen by the rule from the steps since the last one (`built_at`), then build().
  void rebuild(Particles& p, std::size_t blocks, std::int64_t now);
  /// Sets the skin (rule.min <= s <= rule.max for an adaptive rule) and the cell grid it needs;
  /// the lists stay as they are until the next build. Throws std::invalid_argument otherwise.
  void set_skin(double s);
  /// Whether `s` is a skin this list could have chosen (finite, within the rule's bounds).
  bool valid_skin(double s) const;
  /// Replaces the rule (the current skin must lie within its bounds; std::invalid_argument).
  void set_rule(const SkinRule& rule);
  const SkinRule& rule() const { return s_.rule; }

  /// Grain pairs (i < j by slot): entries start[i] .. start[i+1].
  std::vector<std::uint32_t> start, partner;
  std::vector<Vec3> spring;
  /// Per pair entry: 1 while the two grains touch (as of the last force evaluation), else 0. A
  /// contact found with the flag 0 is a contact onset. Invariant kept by the force loop: a
  /// non-zero spring has its flag set, so clearing a flag is what clears a history.
  std::vector<std::uint8_t> touch;
  /// Grain-texture pairs: entries tstart[i] .. tstart[i+1], tpartner = texture index.
  std::vector<std::uint32_t> tstart, tpartner;
  std::vector<Vec3> tspring;
  std::vector<std::uint8_t> ttouch;  ///< as `touch`, per grain-texture entry
  /// Positions at the last build (for the skin/2 rebuild criterion).
  Vec3Array x_at_build;
  std::int64_t builds = 0;
  /// The step count whose positions the last build listed (0: the initial build).
  std::int64_t built_at = 0;
  RebuildCriterion criterion = RebuildCriterion::Absolute;

  const std::vector<TextureSphere>& texture() const { return texture_; }
  double skin() const { return s_.skin; }

 private:
  struct History {
    std::uint32_t other;
    Vec3 value;
    std::uint8_t touch;
  };
  void collect_history(const Particles& p);
  void grid_cells();  // cell grid and stencil for the cut-off 2 max_radius + skin
  // Whether skin s is valid under `rule`: positive, finite, within the rule's bounds, and the
  // bounds within what the texture bins allow.
  bool fits(const SkinRule& rule, double s) const;
  // The further steps of build, in this order (engine/neighbors.cpp). Always inlined: build stays
  // one function as before the split, and its inner pair loop the same instructions.
  [[gnu::always_inline]] inline void sort_by_cell(Particles& p, std::size_t blocks);   // cell_start_; permutes p
  [[gnu::always_inline]] inline void list_pairs(const Particles& p, std::size_t blocks);  // start, partner, ...
  [[gnu::always_inline]] inline void list_texture(const Particles& p, std::size_t blocks);  // tstart, tpartner, ...
  [[gnu::always_inline]] inline void carry_history(const Particles& p, std::size_t blocks);  // onto the new entries
  // Their work on one range (grains by slot, or cells), shared by the serial and blocked builds.
  [[gnu::always_inline]] inline void cells_of(const Particles& p, std::size_t i0, std::size_t i1);
  [[gnu::always_inline]] inline std::size_t pairs_of_cells(const Particles& p, std::size_t c0, std::size_t c1,
                                                           std::vector<std::uint32_t>& out);
  [[gnu::always_inline]] inline void texture_of(const Particles& p, std::size_t i0, std::size_t i1,
                                                std::vector<std::uint32_t>& out);
  [[gnu::always_inline]] inline void carry_of(const Particles& p, std::size_t i0, std::size_t i1);
  /// Joins per-block lists (grains [grain_bound[b], grain_bound[b+1]) listed in lists[b] from
  /// 0, their first entries in first[]) into one CSR list, in block order.
  void join_blocks(std::size_t blocks, const std::vector<std::size_t>& grain_bound,
                   std::vector<std::vector<std::uint32_t>>& lists, const std::vector<std::size_t>& sizes,
                   std::vector<std::uint32_t>& first, std::vector<std::uint32_t>& joined);
  NeighborSettings s_{};
  std::vector<TextureSphere> texture_;
  std::vector<std::uint32_t> tbin_start_;  // texture spheres sorted by z bin
  int tbins_ = 1;
  double tbin_width_ = 1;
  double bin_skin_ = 0;  // the largest skin the texture bins allow (configure) [m]
  int ncx_ = 1, ncz_ = 1;
  double cell_x_ = 1, cell_z_ = 1;
  std::vector<std::uint32_t> cell_start_, cell_of_, order_, count_;
  std::vector<std::vector<std::uint32_t>> block_list_;  // the blocked build's per-block lists
  std::vector<std::size_t> block_size_, block_grain_;
  // Per cell (CSR): runs [first, last] of consecutive neighbour cells with index >= its own.
  std::vector<std::uint32_t> stencil_start_, stencil_;
  // History by permanent id (CSR): pair history stored under the smaller id, value as seen by it.
  std::vector<std::uint32_t> hist_start_, thist_start_;
  std::vector<History> hist_, thist_;
};

/// Running reduction of the rebuild criterion over the grains of one step: feed every grain's
/// displacement since the last build (z by minimum image), then ask needed().
///
/// Absolute: rebuild when max_i |u_i| > skin/2, so no pair distance changed by more than the skin.
/// BulkRelative: the list stays valid if |u_i - s| <= skin/2 for every i, for any one shift s
/// (|u_i - u_j| <= skin). With s = (0, 0, s_z) and s_z the mid-range of u_z, max_i |u_i - s|^2 <=
/// max_i (u_x^2 + u_y^2) + ((max u_z - min u_z) / 2)^2, which needs only maxima and minima
/// accumulated in the same pass as the drift (no state beyond x_at_build, which checkpoints hold).
/// The minimum image of u_z is right while the bulk has moved less than L/2: a rebuild is also
/// forced once any |u_z| exceeds L/4 (grains move far less than L/4 in one step).
/// BulkRelativeTextured: the BulkRelative test, or max_i |u_i| > skin (the texture list, built
/// with the same skin against spheres that do not move).
struct RebuildCheck {
  /// Beyond any displacement [m]: the extremes of u_z start at -kFar and kFar, so that the first
  /// grain's u_z replaces them.
  static constexpr double kFar = 1e300;
  double max_r2 = 0;                 ///< Absolute: max |u|^2; BulkRelative: max u_x^2 + u_y^2
  double max_z = -kFar, min_z = kFar;  ///< BulkRelative: extremes of u_z
  double max_abs2 = 0;               ///< BulkRelativeTextured: max |u|^2

  template <RebuildCriterion C>
  void add(const Vec3& u) {
    if constexpr (C == RebuildCriterion::Absolute) {
      // Written out, (u_x^2 + u_y^2) + u_z^2: the order the vectorised pass uses (kick_drift.cpp).
      max_r2 = std::max(max_r2, u.x() * u.x() + u.y() * u.y() + u.z() * u.z());
    } else {
      const double r2 = u.x() * u.x() + u.y() * u.y();
      max_r2 = std::max(max_r2, r2);
      max_z = std::max(max_z, u.z());
      min_z = std::min(min_z, u.z());
      if constexpr (C == RebuildCriterion::BulkRelativeTextured) max_abs2 = std::max(max_abs2, r2 + u.z() * u.z());
    }
  }
  /// The reduction over two sets of grains from the reductions of each (maxima and minima: exact
  /// in any order).
  void merge(const RebuildCheck& o) {
    max_r2 = std::max(max_r2, o.max_r2);
    max_z = std::max(max_z, o.max_z);
    min_z = std::min(min_z, o.min_z);
    max_abs2 = std::max(max_abs2, o.max_abs2);
  }
  template <RebuildCriterion C>
  bool needed(double skin, double length) const {
    const double limit2 = 0.25 * skin * skin;
    if constexpr (C == RebuildCriterion::Absolute) {
      return max_r2 > limit2;
    } else {
      if (max_z < min_z) return false;  // no grains
      const double h = 0.5 * (max_z - min_z);
      const bool bulk = max_r2 + h * h > limit2 || max_z > 0.25 * length || min_z < -0.25 * length;
      if constexpr (C == RebuildCriterion::BulkRelativeTextured) return bulk || max_abs2 > skin * skin;
      else return bulk;
    }
  }
};

}  // namespace pipeflow
