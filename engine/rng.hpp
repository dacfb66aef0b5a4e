// A small, portable random source: the same seed gives the same numbers with any compiler
// and standard library (std::uniform_real_distribution does not promise that).
#pragma once
#include <cstdint>
#include <random>

namespace pipeflow {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 gen_;
};

}  // namespace pipeflow
