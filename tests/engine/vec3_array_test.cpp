// Vec3Array (engine/vec3_array.hpp): component storage, alignment, padding and growth.
#include <gtest/gtest.h>

#include <cstdint>

#include "engine/particles.hpp"
#include "engine/vec3_array.hpp"

namespace pipeflow {
namespace {

TEST(Vec3Array, ElementsLiveInThreeAlignedZeroPaddedComponentArrays) {
  Vec3Array a;
  for (int i = 0; i < 11; ++i) a.push_back(Vec3(i, 10 + i, 100 + i));
  ASSERT_EQ(a.size(), 11u);
  EXPECT_EQ(a.stride() % kVec3Pad, 0u);
  EXPECT_GE(a.stride(), a.size());
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a.component(c)) % 64, 0u) << "component " << c;
    for (std::size_t i = a.size(); i < a.stride(); ++i) EXPECT_EQ(a.component(c)[i], 0.0);
  }
  for (int i = 0; i < 11; ++i) {
    EXPECT_EQ(a.x()[i], i);
    EXPECT_EQ(a.y()[i], 10 + i);
    EXPECT_EQ(a.z()[i], 100 + i);
    EXPECT_EQ(a.get(i), Vec3(i, 10 + i, 100 + i));
  }
}

TEST(Vec3Array, ViewsWritesResizeAndEqualityAgree) {
  Vec3Array a(3);
  a[1] = Vec3(1, 2, 3);
  a[1].z() += 1;
  a.ptr().add(2, Vec3(1, 1, 1));
  a.ptr().sub(2, Vec3(0, 2, 0));
  a.set(0, Vec3(-1, -2, -3));
  EXPECT_EQ(a.to_vector(), (std::vector<Vec3>{Vec3(-1, -2, -3), Vec3(1, 2, 4), Vec3(1, -1, 1)}));
  const Vec3Array b = Vec3Array::from_vector(a.to_vector());
  EXPECT_TRUE(a == b);
  Vec3Array d = b;
  d.set(2, Vec3(1, -1, 1 + 1e-16 * 4));
  EXPECT_FALSE(b == d);
  a.resize(1);
  a.resize(3);  // the grown elements are zero again
  EXPECT_EQ(a.get(0), Vec3(-1, -2, -3));
  EXPECT_EQ(a.get(2), Vec3::Zero());
  EXPECT_FALSE(a == b);
}

TEST(Vec3Array, CopiesKeepTheValuesAndAMovedFromArrayIsEmpty) {
  Vec3Array a;
  for (int i = 0; i < 9; ++i) a.push_back(Vec3(i, -i, 2 * i));
  Vec3Array b = a;
  EXPECT_TRUE(a == b);
  Vec3Array c = std::move(a);
  EXPECT_TRUE(c == b);
  EXPECT_EQ(a.size(), 0u);  // NOLINT(bugprone-use-after-move): the moved-from state is the point
  EXPECT_EQ(a.stride(), 0u);
  a.push_back(Vec3(1, 2, 3));  // usable again
  EXPECT_EQ(a.get(0), Vec3(1, 2, 3));
  Vec3Array d;
  d = std::move(c);
  EXPECT_TRUE(d == b);
  EXPECT_EQ(c.size(), 0u);  // NOLINT(bugprone-use-after-move)
}

TEST(Vec3Array, ParticlePermutationMovesEveryComponent) {
  Particles p;
  for (int i = 0; i < 10; ++i) p.add(Vec3(i, 2 * i, 3 * i), Vec3(-i, 0, i), 0.001, 2500, 0);
  std::vector<std::uint32_t> order(10);
  for (std::uint32_t k = 0; k < 10; ++k) order[k] = 9 - k;
  p.permute(order);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(p.x.get(k), Vec3(9 - k, 2 * (9 - k), 3 * (9 - k)));
    EXPECT_EQ(p.v.get(k), Vec3(-(9 - k), 0, 9 - k));
    EXPECT_EQ(p.id[k], static_cast<std::uint32_t>(9 - k));
  }
}

}  // namespace
}  // namespace pipeflow
