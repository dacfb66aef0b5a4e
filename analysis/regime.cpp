#include "analysis/regime.hpp"

#include <cmath>

namespace pipeflow::analysis {

const char* regime_name(Regime r) {
  switch (r) {
    case Regime::Jammed: return "jammed";
    case Regime::Steady: return "steady";
    case Regime::DensityWaves: return "density_waves";
    case Regime::FreeFall: return "free_fall";
  }
  return "unknown";
}

std::optional<Regime> regime_from_code(double code) {
  if (!std::isfinite(code)) return std::nullopt;
  // A code is stored as a double; one further than this from an integer is no code of ours.
  constexpr double kCodeTolerance = 1e-9;
  const long c = std::lround(code);
  if (c < static_cast<long>(Regime::Jammed) || c > static_cast<long>(Regime::FreeFall) ||
      std::fabs(code - static_cast<double>(c)) > kCodeTolerance)
    return std::nullopt;
  return static_cast<Regime>(c);
}

Regime classify_regime(const RegimeInput& in, const RegimeThresholds& t) {
  const double q0 = in.mass * std::sqrt(in.gravity * in.pipe_diameter) / in.length;
  if (in.stopped_jammed || std::fabs(in.flux.mean.mean) < t.jam_ratio * q0) return Regime::Jammed;
  if (in.flux.slope > t.free_fall_ratio * in.mass * in.gravity / in.length) return Regime::FreeFall;
  if (in.wave.valid && in.wave.coherence >= t.wave_coherence && in.wave.noise_ratio >= t.wave_noise_ratio)
    return Regime::DensityWaves;
  return Regime::Steady;
}

}  // namespace pipeflow::analysis
