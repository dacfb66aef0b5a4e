#include "engine/simd.hpp"

#include <cstdlib>
#include <stdexcept>

namespace pipeflow {

std::string to_string(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Scalar: return "scalar";
    case SimdIsa::Sse2: return "sse2";
    case SimdIsa::Avx2: return "avx2";
    case SimdIsa::Avx512: return "avx512";
  }
  return "scalar";
}

bool cpu_supports(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Scalar:
    case SimdIsa::Sse2: return true;  // the x86-64 baseline
    case SimdIsa::Avx2: return __builtin_cpu_supports("avx2");
    case SimdIsa::Avx512: return __builtin_cpu_supports("avx512f");
  }
  return false;
}

namespace {
SimdIsa detect() {
  SimdIsa best = SimdIsa::Sse2;
  if (cpu_supports(SimdIsa::Avx2)) best = SimdIsa::Avx2;
  if (cpu_supports(SimdIsa::Avx512)) best = SimdIsa::Avx512;
  const char* cap = std::getenv("PIPEFLOW_SIMD");
  if (!cap || !*cap) return best;
  for (SimdIsa isa : {SimdIsa::Scalar, SimdIsa::Sse2, SimdIsa::Avx2, SimdIsa::Avx512})
    if (to_string(isa) == cap) return isa < best ? isa : best;
  throw std::invalid_argument(std::string("PIPEFLOW_SIMD = '") + cap +
                              "': expected scalar, sse2, avx2 or avx512");
}
}  // namespace

SimdIsa simd_isa() {
  static const SimdIsa isa = detect();
  return isa;
}

}  // namespace pipeflow
