#include "engine/reference_step.hpp"

#include <cmath>

#include "engine/contact/brilliantov.hpp"
#include "engine/contact/liggghts_hertz.hpp"

namespace pipeflow {

ReferenceSimulation::ReferenceSimulation(const Scene& scene, Particles p,
                                         std::vector<TextureSphere> texture)
    : scene_(scene), p_(std::move(p)), tex_(std::move(texture)),
      a_n_(scene.contact_model == ContactModel::Brilliantov ? scene_dissipation(scene) : 0.0),
      onsets_(scene.species.size()) {
  forces();
}

namespace {

/// One contact with the chosen law, parameters computed from scratch for this pair.
ContactForce contact(const Scene& s, double a_n, const ContactPair& pair, const ContactKinematics& k,
                     Vec3& hist) {
  const bool fr = s.material.friction > 0;
  if (s.contact_model == ContactModel::Brilliantov) {
    auto prm = BrilliantovLaw::params(s.material, pair, a_n);
    return fr ? BrilliantovLaw::evaluate<true>(prm, k, hist, s.time.dt)
              : BrilliantovLaw::evaluate<false>(prm, k, hist, s.time.dt);
  }
  auto prm = LiggghtsHertzLaw::params(s.material, pair, a_n);
  return fr ? LiggghtsHertzLaw::evaluate<true>(prm, k, hist, s.time.dt)
            : LiggghtsHertzLaw::evaluate<false>(prm, k, hist, s.time.dt);
}

}  // namespace

Vec3& ReferenceSimulation::history(std::map<std::pair<std::uint32_t, std::uint32_t>, History>& m,
                                   std::uint32_t a, std::uint32_t b, bool& created) {
  const auto [it, inserted] = m.try_emplace({a, b});
  created = inserted;
  it->second.seen = evaluation_;
  return it->second.value;
}

void ReferenceSimulation::forces() {
  ++evaluation_;
  const std::size_t n = p_.size();
  const double L = scene_.pipe.length, R = scene_.pipe_radius();
  for (std::size_t i = 0; i < n; ++i) {
    p_.f[i] = Vec3(0, 0, -kGravity * p_.mass[i]);
    p_.tau[i].setZero();
  }
  auto apply = [&](std::size_t i, const Vec3& d, double rj, const Vec3& vj, const Vec3& wj,
                   const ContactPair& pair, Vec3& hist) -> Vec3 {
    const double dist = d.norm();
    const Vec3 nrm = d / dist;
    const double ri = p_.radius[i];
    const Vec3 vc = p_.v[i] - vj - (ri * p_.omega[i] + rj * wj).cross(nrm);
    const double vn = vc.dot(nrm);
    const ContactForce cf = contact(scene_, a_n_, pair, {ri + rj - dist, -vn, nrm, vc - vn * nrm}, hist);
    p_.f[i] += cf.fn * nrm + cf.ft;
    p_.tau[i] -= ri * nrm.cross(cf.ft);
    return cf.fn * nrm + cf.ft;
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      Vec3 d = p_.x[i] - p_.x[j];
      d.z() -= L * std::round(d.z() / L);
      const double rs = p_.radius[i] + p_.radius[j];
      if (d.norm() >= rs) continue;
      const double ri = p_.radius[i], rj = p_.radius[j];
      const ContactPair pair{ri * rj / (ri + rj), p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j])};
      bool onset = false;
      const Vec3 force = apply(i, d, rj, p_.v[j], p_.omega[j], pair, history(pair_hist_, p_.id[i], p_.id[j], onset));
      if (onset) ++onsets_[p_.species[i]].grain, ++onsets_[p_.species[j]].grain;
      // Newton's third law; torque on j from the same tangential force: -r_j n x F_t.
      p_.f[j] -= force;
      const Vec3 nrm = d.normalized();
      const Vec3 ft = force - force.dot(nrm) * nrm;
      p_.tau[j] -= rj * nrm.cross(ft);
    }
    const Vec3 xi = p_.x[i];
    const double rho = std::hypot(xi.x(), xi.y()), ri = p_.radius[i];
    if (rho > R - ri) {
      // Partner: the nearest wall point, a "sphere" of radius 0 at distance R - rho, so that the
      // overlap is ri - (R - rho) and the normal points into the pipe.
      const Vec3 inward(-xi.x() / rho, -xi.y() / rho, 0);
      const Vec3 d = (R - rho) * inward;
      bool onset = false;
      apply(i, d, 0.0, Vec3::Zero(), Vec3::Zero(), {ri, p_.mass[i]}, history(wall_hist_, p_.id[i], 0, onset));
      if (onset) ++onsets_[p_.species[i]].wall;
    }
    for (std::uint32_t t = 0; t < tex_.size(); ++t) {
      Vec3 d = xi - tex_[t].x;
      d.z() -= L * std::round(d.z() / L);
      const double rs = ri + tex_[t].radius;
      if (d.norm() >= rs) continue;
      const double rt = tex_[t].radius;
      bool onset = false;
      apply(i, d, rt, Vec3::Zero(), Vec3::Zero(), {ri * rt / (ri + rt), p_.mass[i]},
            history(tex_hist_, p_.id[i], t, onset));
      if (onset) ++onsets_[p_.species[i]].texture;
    }
  }
  // A contact that ended loses its history (as the fast path zeroes its spring).
  for (auto* m : {&pair_hist_, &tex_hist_, &wall_hist_})
    for (auto it = m->begin(); it != m->end();)
      it = it->second.seen == evaluation_ ? std::next(it) : m->erase(it);
}

void ReferenceSimulation::advance(std::int64_t steps) {
  const double dt = scene_.time.dt, h = 0.5 * dt, L = scene_.pipe.length;
  for (std::int64_t s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] += h * p_.inv_mass[i] * p_.f[i];
      p_.omega[i] += h * p_.inv_inertia[i] * p_.tau[i];
      p_.x[i] += dt * p_.v[i];
      p_.x[i].z() -= L * std::floor(p_.x[i].z() / L);
    }
    forces();
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.v[i] += h * p_.inv_mass[i] * p_.f[i];
      p_.omega[i] += h * p_.inv_inertia[i] * p_.tau[i];
    }
  }
}

}  // namespace pipeflow
