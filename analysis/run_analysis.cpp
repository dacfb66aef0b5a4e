#include "analysis/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "analysis/flux.hpp"
#include "analysis/batch_means.hpp"
#include "analysis/core_share.hpp"
#include "analysis/growth.hpp"
#include "analysis/index_history.hpp"
#include "analysis/layering.hpp"
#include "analysis/radial_segregation.hpp"
#include "analysis/segregation.hpp"
#include "analysis/texture_frequency.hpp"
#include "analysis/time_window.hpp"
#include "analysis/wave_speed.hpp"

namespace pipeflow::analysis {

const std::vector<std::string>& run_scalar_names() {
  static const std::vector<std::string> names = {
      "flux_trend", "flux_trend_relative", "regime", "bulk_speed", "line_mass_density",
      "wave_speed", "wave_coherence", "wave_amplitude", "wave_noise_ratio",
      "vfd", "vfd_final", "vfd_random", "lacey_index", "texture_frequency", "texture_contacts_per_grain",
      // Segregation that grows, the radial index, the species compared (docs/analysis.md).
      "segregation_species_small", "segregation_species_large", "vfd_cell_width",
      "vfd_last_third_over_floor", "vfd_slope", "vfd_slope_stderr",
      "lacey_last_third_over_floor", "lacey_slope", "lacey_slope_stderr",
      "radial_segregation", "radial_random", "radial_last_third_over_floor", "radial_slope", "radial_slope_stderr",
      // Index series from t = 0, the core share (docs/analysis.md).
      "radial_segregation_stderr", "radial_build_up_time", "radial_slope_from_start",
      "radial_slope_from_start_stderr",
      "vfd_over_floor", "vfd_over_floor_stderr", "vfd_over_floor_slope", "vfd_over_floor_slope_stderr",
      "vfd_over_floor_slope_from_start", "vfd_over_floor_slope_from_start_stderr", "vfd_over_floor_build_up_time",
      "lacey_over_floor", "lacey_over_floor_stderr", "lacey_over_floor_slope", "lacey_over_floor_slope_stderr",
      "lacey_over_floor_slope_from_start", "lacey_over_floor_slope_from_start_stderr",
      "lacey_over_floor_build_up_time",
      "core_share", "core_share_stderr", "core_share_random", "core_share_noise", "core_share_over_random",
      // Measured collision rates, all grains together [1/s per grain].
      "collision_rate_grain", "collision_rate_wall", "collision_rate_texture"};
  return names;
}

namespace {
const char* const kOnsetKinds[] = {"grain", "wall", "texture"};
std::string rate_name(const char* kind, std::size_t species) {
  return std::string("collision_rate_") + kind + "_s" + std::to_string(species);
}
std::string species_name(const char* name, std::size_t species) {
  return std::string(name) + "_s" + std::to_string(species);
}
}  // namespace

std::vector<std::string> run_scalar_names(std::size_t species) {
  std::vector<std::string> names = run_scalar_names();
  for (std::size_t s = 0; s < species; ++s) {
    for (const char* kind : kOnsetKinds) names.push_back(rate_name(kind, s));
    // <u> of the species over the window: the layering control's input (analysis/layering.hpp).
    names.push_back(species_name("radial_u", s));
    names.push_back(species_name("radial_u_stderr", s));
  }
  return names;
}

namespace {

using Scalars = std::map<std::string, double>;

/// <prefix>_build_up_time, <prefix>_slope[_stderr] (the window), <prefix>_slope_from_start[_stderr],
/// and with `with_mean` <prefix> and <prefix>_stderr (the window's mean).
void add_history(Scalars& out, const std::string& prefix, const std::vector<double>& time,
                 const std::vector<double>& value, double t_start, bool with_mean) {
  const IndexHistory h = index_history(time, value, t_start);
  if (with_mean) {
    out[prefix] = h.window.mean;
    out[prefix + "_stderr"] = h.window.stderr_;
  }
  out[prefix + "_slope"] = h.window_trend.slope;
  out[prefix + "_slope_stderr"] = h.window_trend.stderr_;
  out[prefix + "_slope_from_start"] = h.start_trend.slope;
  out[prefix + "_slope_from_start_stderr"] = h.start_trend.stderr_;
  out[prefix + "_build_up_time"] = h.build_up_time;
}

std::vector<double> ratio(const std::vector<double>& value, const std::vector<double>& floor) {
  std::vector<double> r(value.size());
  for (std::size_t k = 0; k < value.size(); ++k) r[k] = floor[k] > 0 ? value[k] / floor[k] : std::numeric_limits<double>::quiet_NaN();
  return r;
}

/// VFD and Lacey of the smallest against the largest species, with their growth measures.
void add_axial_segregation(Scalars& out, const RunInput& in, const SpeciesPair& pair, std::size_t species) {
  if (!(pair.valid && in.species_maps.size() == species)) return;
  // VFD and Lacey are symmetric in the two species: computed in species order.
  const auto lo = static_cast<std::size_t>(std::min(pair.small, pair.large));
  const auto hi = static_cast<std::size_t>(std::max(pair.small, pair.large));
  const SegregationSeries s =
      segregation_series(in.species_maps[lo], in.species_maps[hi], in.pipe_diameter, in.t_start);
  out["vfd"] = s.vfd_mean;
  out["vfd_final"] = s.vfd_final;
  out["vfd_random"] = s.vfd_random_mean;
  out["lacey_index"] = s.lacey_mean;
  out["vfd_cell_width"] = s.cell_width;
  out["vfd_last_third_over_floor"] = last_third_over_floor(s.time, s.vfd, s.vfd_random, in.t_start);
  const Trend tv = batch_trend(s.time, s.vfd, in.t_start);
  out["vfd_slope"] = tv.slope;
  out["vfd_slope_stderr"] = tv.stderr_;
  out["lacey_last_third_over_floor"] =
      last_third_over_floor(s.time, s.lacey_variance, s.lacey_variance_random, in.t_start);
  const Trend tl = batch_trend(s.time, s.lacey, in.t_start);
  out["lacey_slope"] = tl.slope;
  out["lacey_slope_stderr"] = tl.stderr_;
  add_history(out, "vfd_over_floor", s.time, ratio(s.vfd, s.vfd_random), in.t_start, true);
  add_history(out, "lacey_over_floor", s.time, ratio(s.lacey_variance, s.lacey_variance_random), in.t_start, true);
}

/// The radial index S_r of the smallest against the largest species, with its growth measures.
void add_radial_segregation(Scalars& out, const RunInput& in, const SpeciesPair& pair, std::size_t species) {
  if (!(pair.valid && in.radial_maps.size() == species && in.species_diameters.size() == species)) return;
  const auto small = static_cast<std::size_t>(pair.small), large = static_cast<std::size_t>(pair.large);
  const double R = 0.5 * in.pipe_diameter;
  const RadialGeometry g{R, in.length, R - 0.5 * in.species_diameters[small], R - 0.5 * in.species_diameters[large]};
  const RadialSeries r = radial_segregation_series(in.radial_maps[small], in.radial_maps[large], g, in.t_start);
  out["radial_segregation"] = r.index_mean;
  out["radial_random"] = r.random_mean;
  std::vector<double> magnitude(r.index.size());
  for (std::size_t k = 0; k < r.index.size(); ++k) magnitude[k] = std::fabs(r.index[k]);
  out["radial_last_third_over_floor"] = last_third_over_floor(r.time, magnitude, r.random, in.t_start);
  const IndexHistory h = index_history(r.time, r.index, in.t_start);
  out["radial_slope"] = h.window_trend.slope;
  out["radial_slope_stderr"] = h.window_trend.stderr_;
  out["radial_segregation_stderr"] = h.window.stderr_;
  out["radial_slope_from_start"] = h.start_trend.slope;
  out["radial_slope_from_start_stderr"] = h.start_trend.stderr_;
  out["radial_build_up_time"] = h.build_up_time;

  const CoreGeometry cg{R, in.length, in.species_diameters[small], in.species_diameters[large]};
  std::vector<double> share, random, noise;
  for (int row = in.radial_maps[small].first_row_at(in.t_start); row < in.radial_maps[small].rows; ++row) {
    const CoreShare c = core_share_at(in.radial_maps[small], in.radial_maps[large], row, cg);
    if (!(std::isfinite(c.share) && std::isfinite(c.random) && std::isfinite(c.noise))) continue;
    share.push_back(c.share), random.push_back(c.random), noise.push_back(c.noise);
  }
  if (share.empty()) return;
  const MeanEstimate cs = batch_means(share);
  out["core_share"] = cs.mean;
  out["core_share_stderr"] = cs.stderr_;
  out["core_share_random"] = batch_means(random).mean;
  out["core_share_over_random"] = out["core_share"] / out["core_share_random"];
  out["core_share_noise"] = batch_means(noise).mean;
}

/// <u> of every species over the window (any number of species, one included).
void add_species_u(Scalars& out, const RunInput& in, std::size_t species) {
  if (!(in.radial_maps.size() == species && in.species_diameters.size() == species)) return;
  const double R = 0.5 * in.pipe_diameter;
  for (std::size_t s = 0; s < species; ++s) {
    const std::vector<double> u = mean_u_series(in.radial_maps[s], R, R - 0.5 * in.species_diameters[s], in.length);
    std::vector<double> window;
    for (int row = in.radial_maps[s].first_row_at(in.t_start); row < in.radial_maps[s].rows; ++row)
      if (std::isfinite(u[static_cast<std::size_t>(row)])) window.push_back(u[static_cast<std::size_t>(row)]);
    if (window.empty()) continue;
    const MeanEstimate m = batch_means(window);
    out[species_name("radial_u", s)] = m.mean;
    out[species_name("radial_u_stderr", s)] = m.stderr_;
  }
}

/// Collision rates per species and over all grains [1/s per grain].
void add_collision_rates(Scalars& out, const RunInput& in, std::size_t species) {
  if (!(in.onsets.size() == species && in.species_grains.size() == species)) return;
  for (std::size_t kind = 0; kind < std::size(kOnsetKinds); ++kind) {
    std::vector<double> total(in.time.size(), 0.0);
    double grains = 0;
    bool complete = true;
    for (std::size_t sp = 0; sp < species; ++sp) {
      const OnsetSeries& o = in.onsets[sp];
      const std::vector<double>& c = kind == 0 ? o.grain : kind == 1 ? o.wall : o.texture;
      out[rate_name(kOnsetKinds[kind], sp)] = onset_rate(in.time, c, in.species_grains[sp], in.t_start);
      if (c.size() != in.time.size()) {
        complete = false;
        continue;
      }
      for (std::size_t i = 0; i < c.size(); ++i) total[i] += c[i];
      grains += in.species_grains[sp];
    }
    if (complete) out[std::string("collision_rate_") + kOnsetKinds[kind]] = onset_rate(in.time, total, grains, in.t_start);
  }
}

}  // namespace

std::map<std::string, double> analyze_run(const RunInput& in, const RegimeThresholds& th) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::map<std::string, double> out;
  const std::size_t species = std::max({in.species_maps.size(), in.species_diameters.size(), in.species_grains.size(),
                                        in.radial_maps.size(), in.onsets.size()});
  for (const auto& n : run_scalar_names(species)) out[n] = nan;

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
      if (in_window(in.time[i], in.t_start)) sum += in.texture_contacts[i], ++n;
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
  // Segregation: the smallest species against the largest (docs/analysis.md, k species).
  const SpeciesPair pair = size_extremes(in.species_diameters, static_cast<int>(species));
  if (pair.valid) {
    out["segregation_species_small"] = pair.small;
    out["segregation_species_large"] = pair.large;
  }
  add_axial_segregation(out, in, pair, species);
  add_radial_segregation(out, in, pair, species);
  add_species_u(out, in, species);
  add_collision_rates(out, in, species);
  if (flux.samples >= 2) {
    RegimeInput r{flux, wave, in.mass, in.length, in.pipe_diameter, in.gravity, in.stopped_jammed};
    out["regime"] = static_cast<double>(static_cast<int>(classify_regime(r, th)));
  } else if (in.stopped_jammed) {
    out["regime"] = static_cast<double>(static_cast<int>(Regime::Jammed));
  }
  return out;
}

}  // namespace pipeflow::analysis
