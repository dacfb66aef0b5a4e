#include "engine/particles.hpp"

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

namespace {

/// a[k] = a[order[k]] for every slot k, through tmp (which is left holding a's old storage), the
/// slots gathered in `blocks` ranges.
template <class T>
void apply(std::vector<T>& a, const std::vector<std::uint32_t>& order, std::vector<T>& tmp, std::size_t blocks) {
  const std::size_t n = order.size();
  tmp.resize(a.size());
  for_each_block(blocks, [&](std::size_t b) {
    for (std::size_t k = block_bound(n, blocks, b); k < block_bound(n, blocks, b + 1); ++k) tmp[k] = a[order[k]];
  });
  a.swap(tmp);
}

void apply(Vec3Array& a, const std::vector<std::uint32_t>& order, Vec3Array& tmp, std::size_t blocks) {
  const std::size_t n = order.size();
  tmp.resize(a.size());
  for_each_block(blocks, [&](std::size_t b) {
    for (int c = 0; c < 3; ++c) {
      const double* from = a.component(c);
      double* to = tmp.component(c);
      for (std::size_t k = block_bound(n, blocks, b); k < block_bound(n, blocks, b + 1); ++k) to[k] = from[order[k]];
    }
  });
  std::swap(a, tmp);
}

}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) { permute(order, 1); }

void Particles::permute(const std::vector<std::uint32_t>& order, std::size_t blocks) {
  Vec3Array c3;
  std::vector<Vec3> t3;
  std::vector<double> t1;
  apply(x, order, c3, blocks);
  apply(v, order, c3, blocks);
  apply(omega, order, c3, blocks);
  apply(f, order, c3, blocks);
  apply(tau, order, c3, blocks);
  apply(wall_spring, order, t3, blocks);
  apply(radius, order, t1, blocks);
  apply(mass, order, t1, blocks);
  apply(inv_mass, order, t1, blocks);
  apply(inv_inertia, order, t1, blocks);
  std::vector<std::uint8_t> t8;
  apply(wall_touch, order, t8, blocks);
  std::vector<std::uint16_t> ts;
  apply(species, order, ts, blocks);
  std::vector<std::uint32_t> ti;
  apply(id, order, ti, blocks);
}

}  // namespace pipeflow
