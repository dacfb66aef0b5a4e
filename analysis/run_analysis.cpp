#include "analysis/run_analysis.hpp"

#include <cmath>
#include <limits>

#include "analysis/flux.hpp"
#include "analysis/segregation.hpp"
#include "analysis/texture_frequency.hpp"
#include "analysis/wave_speed.hpp"

namespace pipeflow::analysis {

const std::vector<std::string>& run_scalar_names() {
  static const std::vector<std::string> names = {
      "flux_trend", "flux_trend_relative", "regime", "bulk_speed", "line_mass_density",
      "wave_speed", "wave_coherence", "wave_amplitude", "wave_noise_ratio",
      "vfd", "vfd_final", "vfd_random", "lacey_index", "texture_frequency", "texture_contacts_per_grain"};
  return names;
}

std::map<std::string, double> analyze_run(const RunInput& in, const RegimeThresholds& th) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::map<std::string, double> out;
  for (const auto& n : run_scalar_names()) out[n] = nan;

  const FluxStats flux = flux_stats(in.time, in.mass_flux, in.t_start);
  out["flux_trend"] = flux.slope;
  out["flux_trend_relative"] = flux.relative_change;
  const double u = bulk_speed(flux.mean.mean, in.mass, in.length);
  out["bulk_speed"] = u;
  out["line_mass_density"] = in.mass / in.length;
  out["texture_frequency"] = texture_frequency(in.texture_turns, u, in.length);

  if (!in.texture_contacts.empty() && in.particles > 0 && in.texture_contacts.size() == in.time.size()) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < in.time.size(); ++i)
      if (in.time[i] >= in.t_start - 1e-12) sum += in.texture_contacts[i], ++n;
    if (n) out["texture_contacts_per_grain"] = sum / n / in.particles;
  }

  WaveSpeed wave;
  if (!in.species_maps.empty()) {
    wave = wave_speed(sum_maps(in.species_maps), in.t_start);
    if (wave.valid) {
      out["wave_speed"] = wave.speed;
      out["wave_coherence"] = wave.coherence;
      out["wave_amplitude"] = wave.amplitude;
      out["wave_noise_ratio"] = wave.noise_ratio;
    }
  }
  if (in.species_maps.size() == 2) {
    const SegregationSeries s =
        segregation_series(in.species_maps[0], in.species_maps[1], in.pipe_diameter, in.t_start);
    out["vfd"] = s.vfd_mean;
    out["vfd_final"] = s.vfd_final;
    out["vfd_random"] = s.vfd_random_mean;
    out["lacey_index"] = s.lacey_mean;
  }
  if (flux.samples >= 2) {
    RegimeInput r{flux, wave, in.mass, in.length, in.pipe_diameter, in.gravity, in.stopped_jammed};
    out["regime"] = static_cast<double>(static_cast<int>(classify_regime(r, th)));
  } else if (in.stopped_jammed) {
    out["regime"] = static_cast<double>(static_cast<int>(Regime::Jammed));
  }
  return out;
}

}  // namespace pipeflow::analysis
