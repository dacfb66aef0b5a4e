// Flow regime of a run from its flux statistics and its density-wave measurement.
//
// Scales (M total grain mass, L pipe length, D pipe diameter, g gravity):
//   free-fall flux growth  dq/dt = M g / L   (q = -sum m v_z / L and dv_z/dt = -g for every grain)
//   granular flux scale    q_0   = M sqrt(g D) / L  (all grains moving at the speed sqrt(g D))
// Rules, first match wins:
//   jammed        the run stopped as jammed, or |<q>| < jam_ratio * q_0           (default 0.01)
//   free_fall     dq/dt > free_fall_ratio * M g / L: the bulk still accelerates at more than this
//                 fraction of g over the window, i.e. walls and texture do not yet hold it (0.5)
//   density_waves a travelling pattern: coherence >= wave_coherence (0.5) and a density variance of
//                 at least wave_noise_ratio (2) times the Poisson variance of independent grains
//   steady        anything else
#pragma once
#include <optional>
#include <string>

#include "analysis/flux.hpp"
#include "analysis/wave_speed.hpp"

namespace pipeflow::analysis {

/// Stored as the scalar `regime` (the number).
enum class Regime : int { Jammed = 0, Steady = 1, DensityWaves = 2, FreeFall = 3 };

const char* regime_name(Regime r);
/// The regime of a stored code (NaN or unknown: nullopt).
std::optional<Regime> regime_from_code(double code);

struct RegimeThresholds {
  double jam_ratio = 0.01;
  double free_fall_ratio = 0.5;
  double wave_coherence = 0.5;
  double wave_noise_ratio = 2.0;
};

struct RegimeInput {
  FluxStats flux;
  WaveSpeed wave;
  double mass = 0;           ///< M [kg]
  double length = 1;         ///< L [m]
  double pipe_diameter = 0;  ///< D [m]
  double gravity = 9.81;     ///< g [m/s^2]
  bool stopped_jammed = false;
};

Regime classify_regime(const RegimeInput& in, const RegimeThresholds& t = {});

}  // namespace pipeflow::analysis
