#include "engine/particles.hpp"

#include <utility>

#include "engine/parallel.hpp"

namespace pipeflow {

void Particles::add(const Vec3& pos, const Vec3& vel, double r, double density,
                    std::uint16_t sp) {
  const double m = sphere_mass(r, density);  // [kg]
  x.push_back(pos);
  v.push_back(vel);
  omega.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  tau.push_back(Vec3::Zero());
  wall_spring.push_back(Vec3::Zero());
  wall_touch.push_back(0);
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));  // I = 2/5 m r^2
  species.push_back(sp);
  id.push_back(static_cast<std::uint32_t>(id.size()));
}

void Particles::resize(std::size_t n) {
  for (Vec3Array* a : {&x, &v, &omega, &f, &tau}) a->resize(n);
  wall_spring.resize(n);
  wall_touch.resize(n);
  for (std::vector<double>* a : {&radius, &mass, &inv_mass, &inv_inertia}) a->resize(n);
  species.resize(n);
  id.resize(n);
}

namespace {

/// to[k] = from[order[k]] for the slots k of [k0, k1).
template <class T>
void gather(const std::vector<T>& from, const std::vector<std::uint32_t>& order, std::vector<T>& to,
            std::size_t k0, std::size_t k1) {
  for (std::size_t k = k0; k < k1; ++k) to[k] = from[order[k]];
}

void gather(const Vec3Array& from, const std::vector<std::uint32_t>& order, Vec3Array& to, std::size_t k0,
            std::size_t k1) {
  for (int c = 0; c < 3; ++c) {
    const double* a = from.component(c);
    double* b = to.component(c);
    for (std::size_t k = k0; k < k1; ++k) b[k] = a[order[k]];
  }
}

}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  Particles scratch;
  permute(order, scratch, 1);
}

void Particles::permute(const std::vector<std::uint32_t>& order, Particles& scratch, std::size_t blocks) {
  const std::size_t n = size();
  scratch.resize(n);
  for_each_block(blocks, [&](std::size_t b) {
    const std::size_t k0 = block_bound(n, blocks, b), k1 = block_bound(n, blocks, b + 1);
    gather(x, order, scratch.x, k0, k1);
    gather(v, order, scratch.v, k0, k1);
    gather(omega, order, scratch.omega, k0, k1);
    gather(f, order, scratch.f, k0, k1);
    gather(tau, order, scratch.tau, k0, k1);
    gather(wall_spring, order, scratch.wall_spring, k0, k1);
    gather(wall_touch, order, scratch.wall_touch, k0, k1);
    gather(radius, order, scratch.radius, k0, k1);
    gather(mass, order, scratch.mass, k0, k1);
    gather(inv_mass, order, scratch.inv_mass, k0, k1);
    gather(inv_inertia, order, scratch.inv_inertia, k0, k1);
    gather(species, order, scratch.species, k0, k1);
    gather(id, order, scratch.id, k0, k1);
  });
  std::swap(*this, scratch);
}

}  // namespace pipeflow
