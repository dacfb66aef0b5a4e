// ForceLoop<Law, F>: every contact force and torque of a step, the one shared loop over contacts
// (grain pairs, cylinder wall, texture spheres). The scan of the neighbour lists writes the
// contacts it finds into batches, the batches are evaluated W contacts per instruction
// (engine/contact/batch.hpp), and the results are added in list order. Where what is not grain
// i's own goes is the sums policy S (engine/force_sums.hpp): SerialSums for the serial step,
// ChunkSums for a chunk of grains (engine/chunked_step.hpp). The contact law is the template
// argument Law (engine/contact/); F says which features the scene uses (engine/features.hpp).
#pragma once
#include <algorithm>
#include <cstddef>
#include <utility>

#include "engine/contact/batch.hpp"
#include "engine/contact/kinematics.hpp"
#include "engine/engine.hpp"
#include "engine/features.hpp"
#include "engine/force_sums.hpp"
#include "engine/isa_dispatch.hpp"
#include "engine/material.hpp"
#include "engine/neighbors.hpp"

namespace pipeflow {

template <class Law, class F>
class ForceLoop : public Engine {
 public:
  using Params = typename Law::Params;

 protected:
  /// The engine's state and the law's parameters of every species pair, of each species against
  /// the cylinder and against a texture sphere.
  ForceLoop(const Scene& scene, Particles p, std::vector<TextureSphere> texture, double a_n, SimdIsa isa)
      : Engine(scene, std::move(p), std::move(texture), a_n, isa) {
    const std::size_t ns = scene_.species.size();
    auto mass_of = [&](std::size_t s) {
      const double r = 0.5 * scene_.species[s].diameter;
      return sphere_mass(r, scene_.species[s].density);
    };
    const double rg = 0.5 * scene_.texture_diameter();
    for (std::size_t a = 0; a < ns; ++a) {
      const double ra = 0.5 * scene_.species[a].diameter, ma = mass_of(a);
      for (std::size_t b = 0; b < ns; ++b) {
        const double rb = 0.5 * scene_.species[b].diameter, mb = mass_of(b);
        pair_.push_back(Law::params(scene_.material, {ra * rb / (ra + rb), ma * mb / (ma + mb)}, a_n_));
      }
      // Flat-wall approximation for the cylinder: R_eff = r; the wall has infinite mass.
      wall_.push_back(Law::params(scene_.material, {ra, ma}, a_n_));
      texture_params_.push_back(Law::params(scene_.material, {ra * rg / (ra + rg), ma}, a_n_));
    }
  }

  NeighborList& neighbors() override { return nl_; }
  const NeighborList& neighbors() const override { return nl_; }

  /// Adds every contact force and torque to f and tau (which hold gravity, see
  /// Simulation::reset_force), on one thread.
  ///
  /// Shape: most listed entries are not in contact, so the scan over a grain's list is a tight
  /// loop on plain doubles (distance test, touch-flag clearing). A contact found is written to
  /// the batch (engine/contact/batch.hpp) as which bodies touch; when the columns may not hold
  /// the next kScanBlock grains' contacts (and after the last grain), every held contact is
  /// evaluated W per instruction, and the forces are then added grain by grain in list order
  /// (apply_batch), so the sums are the one-by-one loop's.
  ///
  /// Contact onsets: every list entry (and every grain for the cylinder) carries a touch flag,
  /// set while in contact. A contact found with its flag 0 is an onset (one increment of the
  /// species' counter); an entry found apart with its flag 1 has just separated: the flag and the
  /// tangential history are cleared together (a set history implies a set flag, so the apart
  /// path reads one byte instead of the 24-byte history).
  template <int W>
  [[gnu::always_inline]] void compute_forces() {
    SerialSums<F> sums{{StepCounters{}, max_overlap_ratio_, max_approach_speed_}};
    find_longest_list();
    force_range<W>(0, p_.size(), sums, onsets_.data(), batch_);
    counters_ = sums.c;
    max_overlap_ratio_ = sums.max_ratio;
    max_approach_speed_ = sums.max_approach;
  }

  /// The force loop over the grains i0 <= i < i1 (their own list entries, wall and texture). S
  /// says where what is not grain i's own goes: SerialSums onto the partner grains and into the
  /// running sums, ChunkSums into per-entry buffers that the chunked step's gather adds in the
  /// serial order.
  template <int W, class S>
  [[gnu::always_inline]] void force_range(std::size_t i0, std::size_t i1, S& sums, ContactOnsets* __restrict onsets,
                                          ContactBatch& batch) {
    const double L = scene_.pipe.length, halfL = 0.5 * L, R = scene_.pipe_radius();
    // Raw array pointers: the arrays do not alias (a promise to the compiler).
    const double* __restrict px = p_.x.x();
    const double* __restrict py = p_.x.y();
    const double* __restrict pz = p_.x.z();
    const double* __restrict radius = p_.radius.data();
    const std::uint16_t* __restrict species = p_.species.data();
    const std::uint32_t ns = static_cast<std::uint32_t>(scene_.species.size());
    const std::uint32_t* __restrict start = nl_.start.data();
    const std::uint32_t* __restrict partner = nl_.partner.data();
    Vec3* __restrict spring = nl_.spring.data();
    std::uint8_t* __restrict touch = nl_.touch.data();
    std::uint8_t* __restrict wall_touch = p_.wall_touch.data();
    const GrainArrays a{std::as_const(p_.v).ptr(), std::as_const(p_.omega).ptr(), p_.f.ptr(), p_.tau.ptr()};
    // The columns as locals: their pointers stay in registers (or the stack) instead of being
    // reloaded from the batch after every store through a double*.
    ContactColumns pc = batch[ContactKind::Pair], wc = batch[ContactKind::Wall], tc = batch[ContactKind::Texture];
    // Grains in blocks of kScanBlock, the batch evaluated before a block whose entries might not
    // fit: at most `longest` pair or texture entries a grain (batch_room keeps the columns at least
    // twice kScanBlock * longest long).
    const std::size_t longest = batch_room(batch);
    if (pc.capacity != batch.capacity())
      pc = batch[ContactKind::Pair], wc = batch[ContactKind::Wall], tc = batch[ContactKind::Texture];
    const std::size_t full = pc.capacity - kScanBlock * longest;
    constexpr int FW = step_width<W>;  // the contact flush's width
    for (std::size_t i = i0; i < i1; ++i) {
      if ((i - i0) % kScanBlock == 0 && (pc.n > full || wc.n > full || tc.n > full)) flush<FW>(sums, pc, wc, tc, a);
      const double xi = px[i], yi = py[i], zi = pz[i], ri = radius[i];
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        const double dx = xi - px[j], dy = yi - py[j];
        double dz = zi - pz[j];
        if (dz > halfL) dz -= L;
        else if (dz < -halfL) dz += L;
        const double rsum = F::poly ? ri + radius[j] : 2 * ri;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rsum * rsum) {
          if (touch[k]) {
            separate(touch[k], spring[k]);
            sums.apart(j, k);
          }
          continue;
        }
        if (!touch[k]) pair_onset(touch[k], i, j, onsets);
        const std::size_t q = pc.n++;
        pc.i[q] = static_cast<std::uint32_t>(i), pc.j[q] = j, pc.k[q] = k;
        if constexpr (F::poly) pc.prm[q] = species[i] * ns + species[j];
      }
      // Cylinder wall: contact when the distance from the axis rho > R - r.
      const double lim = R - ri;
      const double rho2 = xi * xi + yi * yi;
      if (rho2 > lim * lim) {
        if (!wall_touch[i]) fixed_onset(wall_touch[i], i, &ContactOnsets::wall, onsets);
        const std::size_t q = wc.n++;
        wc.i[q] = static_cast<std::uint32_t>(i);
        if constexpr (F::poly) wc.prm[q] = species[i];
      } else if (wall_touch[i]) {
        separate(wall_touch[i], p_.wall_spring[i]);
      }
      if constexpr (F::texture) {
        const TextureSphere* __restrict tex = nl_.texture().data();
        const std::uint32_t* __restrict tpartner = nl_.tpartner.data();
        std::uint8_t* __restrict ttouch = nl_.ttouch.data();
        for (std::uint32_t k = nl_.tstart[i]; k < nl_.tstart[i + 1]; ++k) {
          const TextureSphere& t = tex[tpartner[k]];
          const double dx = xi - t.x.x(), dy = yi - t.x.y();
          double dz = zi - t.x.z();
          if (dz > halfL) dz -= L;
          else if (dz < -halfL) dz += L;
          const double rsum = ri + t.radius, r2 = dx * dx + dy * dy + dz * dz;
          if (r2 >= rsum * rsum) {
            if (ttouch[k]) separate(ttouch[k], nl_.tspring[k]);
            continue;
          }
          if (!ttouch[k]) fixed_onset(ttouch[k], i, &ContactOnsets::texture, onsets);
          const std::size_t q = tc.n++;
          tc.i[q] = static_cast<std::uint32_t>(i), tc.k[q] = k;
          if constexpr (F::poly) tc.prm[q] = species[i];
        }
      }
    }
    flush<FW>(sums, pc, wc, tc, a);
  }

  /// The most pair or texture entries of one grain in the current lists, found again after each
  /// build. Called where one thread runs (compute_forces, and before a step's chunks), so the
  /// chunks only read it.
  void find_longest_list() {
    if (longest_at_build_ != nl_.builds) find_longest_list_after_build();
  }

  NeighborList nl_;

 private:
  /// The pass of find_longest_list, out of the step loop (it runs once per build).
  [[gnu::noinline]] void find_longest_list_after_build() {
    longest_at_build_ = nl_.builds;
    longest_ = 1;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      longest_ = std::max<std::size_t>(longest_, nl_.start[i + 1] - nl_.start[i]);
      if constexpr (F::texture) longest_ = std::max<std::size_t>(longest_, nl_.tstart[i + 1] - nl_.tstart[i]);
    }
  }
  /// The batch's columns made at least 2 kScanBlock times the longest list, and never shorter than
  /// kMinBatch; returns that list's length (find_longest_list).
  std::size_t batch_room(ContactBatch& batch) const {
    batch.reserve(std::max<std::size_t>(kMinBatch, 2 * kScanBlock * longest_));
    return longest_;
  }

  /// flush_batch at width W, in the flattened clone compiled for that width's instruction set
  /// (IsaClone, engine/isa_dispatch.hpp: noinline, so that the scan's loop stays small and keeps
  /// its registers). W is a step width (step_width: 2 in sanitizer builds, whatever the loop's W).
  ///
  /// The clone takes the lambda: one pointer to the arguments on the stack. Passed as six pointers
  /// in registers instead, as the per-set functions before it took them, they cost the scan's loop
  /// more instructions (callgrind; docs/performance.md, "The inlining check").
  template <int W, class S>
  [[gnu::always_inline]] void flush(S& sums, ContactColumns& pc, ContactColumns& wc, ContactColumns& tc,
                                    const GrainArrays& a) {
    static_assert(W == step_width<W>, "one flush clone per step width");
    at_width<W, Inlining::Flatten>([&]<int V> [[gnu::always_inline]] () { flush_batch<V>(sums, pc, wc, tc, a); });
  }

  /// Evaluates every contact the columns hold, W per instruction, then adds the results as the
  /// one-by-one loop adds them (apply_batch), and empties the columns.
  template <int W, class S>
  [[gnu::always_inline]] void flush_batch(S& sums, ContactColumns& pc,
                                          ContactColumns& wc, ContactColumns& tc, const GrainArrays& a) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    static_assert(sizeof(TextureSphere) == 4 * sizeof(double) && offsetof(TextureSphere, radius) == 3 * sizeof(double));
    auto in = [&](std::vector<Vec3>& springs, const std::vector<Params>& coefs) {
      return BatchInputs<Params>{std::as_const(p_.x).ptr(), a.v, a.w, p_.radius.data(),
                                 reinterpret_cast<const double*>(nl_.texture().data()), nl_.tpartner.data(),
                                 reinterpret_cast<double*>(springs.data()), coefs.data(), dt_, scene_.pipe.length,
                                 scene_.pipe_radius()};
    };
    evaluate_batch<Law, ContactKind::Pair, W, F::friction, F::poly>(pc, in(nl_.spring, pair_));
    evaluate_batch<Law, ContactKind::Wall, W, F::friction, F::poly>(wc, in(p_.wall_spring, wall_));
    if constexpr (F::texture)
      evaluate_batch<Law, ContactKind::Texture, W, F::friction, F::poly>(tc, in(nl_.tspring, texture_params_));
    apply_batch(sums, pc, wc, tc, a);
  }

  /// The evaluated contacts, grain by grain (in slot order; a grain without contacts adds
  /// nothing): its pairs in list order (the reaction onto the partner as each comes), its wall
  /// contact, its texture contacts, then its own sums: the order of the one-by-one loop, so the
  /// same bits. Empties the columns.
  template <class S>
  [[gnu::always_inline]] void apply_batch(S& s, ContactColumns& pc, ContactColumns& wc, ContactColumns& tc,
                                          const GrainArrays& a) {
    pc.mark_end(), wc.mark_end(), tc.mark_end();
    std::size_t p = 0, w = 0, t = 0;
    for (;;) {
      const std::uint32_t i = std::min(std::min(pc.i[p], wc.i[w]), F::texture ? tc.i[t] : ContactColumns::kEnd);
      if (i == ContactColumns::kEnd) break;
      GrainSums g;
      for (; pc.i[p] == i; ++p) {
        const Vec3 force(pc.fx[p], pc.fy[p], pc.fz[p]);
        if constexpr (F::friction) {
          g.tau -= Vec3(pc.tx[p], pc.ty[p], pc.tz[p]);
          s.react(a, pc.j[p], pc.k[p], force, Vec3(pc.ux[p], pc.uy[p], pc.uz[p]));
        } else {
          s.react(a, pc.j[p], pc.k[p], force, Vec3::Zero());
        }
        g.f += force;
        ++s.c.pair_contacts;
        s.max_ratio = std::max(s.max_ratio, pc.ratio[p]);
        s.max_approach = std::max(s.max_approach, pc.approach[p]);
      }
      if (wc.i[w] == i) {
        apply_fixed(wc, w, g, s);
        ++s.c.wall_contacts;
        ++w;
      }
      if constexpr (F::texture) {
        for (; tc.i[t] == i; ++t) {
          apply_fixed(tc, t, g, s);
          ++s.c.texture_contacts;
        }
      }
      s.own(a, i, g);
    }
    pc.n = wc.n = tc.n = 0;
  }

  /// Contact q of a fixed body (cylinder or texture sphere) onto grain i's sums.
  template <class S>
  [[gnu::always_inline]] static void apply_fixed(const ContactColumns& c, std::size_t q, GrainSums& g, S& s) {
    s.max_approach = std::max(s.max_approach, c.approach[q]);
    const Vec3 force(c.fx[q], c.fy[q], c.fz[q]);
    if constexpr (F::friction) g.tau -= Vec3(c.tx[q], c.ty[q], c.tz[q]);
    g.f += force;
    s.fixed_force_z(force.z());
    s.max_ratio = std::max(s.max_ratio, c.ratio[q]);
  }

  /// A contact that was on (flag set) is found apart: clear the flag and, with friction, the
  /// tangential history (the history of a contact that is over is forgotten, docs/physics.md).
  static void separate(std::uint8_t& flag, Vec3& history) {
    flag = 0;
    if constexpr (F::friction) history.setZero();
  }
  /// Species slot of grain i in the onset table (0 when there is one species).
  std::size_t onset_species(std::size_t i) const {
    if constexpr (F::poly) return p_.species[i];
    else return 0;
  }
  /// Pair (i, j) found in contact with its flag 0: one new contact for each of the two grains.
  void pair_onset(std::uint8_t& flag, std::size_t i, std::uint32_t j, ContactOnsets* __restrict onsets) const {
    flag = 1;
    ++onsets[onset_species(i)].grain;
    ++onsets[onset_species(j)].grain;
  }
  /// Grain i found touching a fixed body (cylinder or texture sphere) with its flag 0.
  void fixed_onset(std::uint8_t& flag, std::size_t i, std::int64_t ContactOnsets::*kind,
                   ContactOnsets* __restrict onsets) const {
    flag = 1;
    ++(onsets[onset_species(i)].*kind);
  }

  std::vector<Params> pair_, wall_, texture_params_;  ///< per species pair, per species, per species
  ContactBatch batch_;                                ///< the serial loop's contacts awaiting evaluation
  std::int64_t longest_at_build_ = -1;  ///< the list build longest_ was found for
  std::size_t longest_ = 1;             ///< most pair or texture entries of one grain (find_longest_list)
  static constexpr std::size_t kScanBlock = 8;  ///< grains scanned between two tests of the batch's room
  /// Fewest contacts of each kind the batch's columns hold, so that a dilute start (short lists)
  /// still evaluates its contacts in batches (the batch's fixed capacity before the columns grew
  /// with the lists).
  static constexpr std::size_t kMinBatch = 256;
};

}  // namespace pipeflow
