// The per-run scalars: every name present, regimes of synthetic runs, segregation only for two species.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/run_analysis.hpp"

namespace pipeflow::analysis {
namespace {

RunInput base_input() {
  RunInput in;
  for (int i = 0; i <= 500; ++i) in.time.push_back(i * 0.002);
  in.t_start = 0.2;
  in.mass = 0.06;
  in.length = 1;
  in.pipe_diameter = 0.012;
  in.particles = 1000;
  in.texture_turns = 20;
  return in;
}

/// A radial map over R = 6 mm in 25 bins of equal area (as the engine records D = 12 mm), the same
/// at every sample of `in`: `per_bin` grains in each of bins [from, to), none elsewhere.
DensityMap uniform_radial_map(const RunInput& in, int from, int to, double per_bin) {
  const double R = 0.006, dz = R * R / 25, per_grain = 1 / (std::numbers::pi * dz * in.length);
  DensityMap m;
  m.rows = static_cast<int>(in.time.size());
  m.cols = 25;
  m.dt = 0.002;
  m.dz = dz;
  m.z0 = 0.5 * dz;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < 25; ++c) m.data.push_back(c >= from && c < to ? per_bin * per_grain : 0.0);
  return m;
}

TEST(RunAnalysis, FreeFallRun) {
  RunInput in = base_input();
  for (double t : in.time) in.mass_flux.push_back(in.mass * 9.81 * t / in.length);
  const auto out = analyze_run(in);
  for (const auto& n : run_scalar_names()) EXPECT_TRUE(out.count(n)) << n;
  EXPECT_EQ(out.at("regime"), static_cast<double>(Regime::FreeFall));
  EXPECT_NEAR(out.at("flux_trend"), in.mass * 9.81, 1e-9);
  EXPECT_NEAR(out.at("line_mass_density"), 0.06, 1e-12);
  EXPECT_TRUE(std::isnan(out.at("vfd")));         // no maps
  EXPECT_TRUE(std::isnan(out.at("wave_speed")));
}

TEST(RunAnalysis, SteadyRunWithTwoSpecies) {
  RunInput in = base_input();
  for (std::size_t i = 0; i < in.time.size(); ++i) in.mass_flux.push_back(0.03);
  in.texture_contacts.assign(in.time.size(), 50);
  DensityMap m;
  m.rows = static_cast<int>(in.time.size());
  m.cols = 100;
  m.dt = 0.002;
  m.dz = 0.01;
  m.data.assign(static_cast<std::size_t>(m.rows * m.cols), 500.0);
  in.species_maps = {m, m};
  const auto out = analyze_run(in);
  EXPECT_EQ(out.at("regime"), static_cast<double>(Regime::Steady));
  EXPECT_NEAR(out.at("bulk_speed"), 0.5, 1e-12);          // q L / M
  EXPECT_NEAR(out.at("texture_frequency"), 10.0, 1e-12);  // 20 turns * 0.5 m/s / 1 m
  EXPECT_NEAR(out.at("texture_contacts_per_grain"), 0.05, 1e-12);
  EXPECT_NEAR(out.at("vfd"), 0.0, 1e-12);
  EXPECT_GT(out.at("lacey_index"), 0.99);
}

TEST(RunAnalysis, JammedStop) {
  RunInput in = base_input();
  in.mass_flux.assign(in.time.size(), 0.0);
  in.stopped_jammed = true;
  EXPECT_EQ(analyze_run(in).at("regime"), static_cast<double>(Regime::Jammed));
}

/// A map of `cols` bins of 1 cm (L = 1 m) at the times of base_input, value(row, col) per bin.
template <class F>
DensityMap axial_map(const RunInput& in, F value) {
  DensityMap m;
  m.rows = static_cast<int>(in.time.size());
  m.cols = 100;
  m.dt = 0.002;
  m.dz = 0.01;
  m.z0 = 0.005;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.data.push_back(value(r, c));
  return m;
}

TEST(RunAnalysis, RunsWithoutRadialMapsOrOnsetsGetNaNNotErrors) {
  // A run stored before radial profiles and onset counts were recorded: two axial maps only.
  RunInput in = base_input();
  in.mass_flux.assign(in.time.size(), 0.03);
  const DensityMap m = axial_map(in, [](int, int) { return 500.0; });
  in.species_maps = {m, m};
  const auto out = analyze_run(in);
  for (const auto& n : run_scalar_names(2)) EXPECT_TRUE(out.count(n)) << n;
  for (const char* n : {"radial_segregation", "radial_random", "radial_slope", "radial_last_third_over_floor",
                        "collision_rate_grain", "collision_rate_texture_s0", "collision_rate_wall_s1"})
    EXPECT_TRUE(std::isnan(out.at(n))) << n;
  EXPECT_NEAR(out.at("vfd"), 0.0, 1e-12);  // the axial indices are there as before
  EXPECT_NEAR(out.at("vfd_slope"), 0.0, 1e-12);
  EXPECT_EQ(out.at("segregation_species_small"), 0);  // no sizes known: species 0 against 1
  EXPECT_EQ(out.at("segregation_species_large"), 1);
}

TEST(RunAnalysis, CollisionRatesFromCumulativeOnsets) {
  // Two species of 400 and 600 grains. Before the window (t < 0.2 s) nothing; from then on each
  // grain of species 0 starts 30 grain, 5 wall and 2 texture contacts per second, species 1
  // 45, 0 and 4: the rates are recovered exactly over the window, the totals weighted by grains.
  RunInput in = base_input();
  in.mass_flux.assign(in.time.size(), 0.03);
  in.species_grains = {400, 600};
  const double per_s[2][3] = {{30, 5, 2}, {45, 0, 4}};
  for (int sp = 0; sp < 2; ++sp) {
    OnsetSeries o;
    for (double t : in.time) {
      const double n = in.species_grains[static_cast<std::size_t>(sp)] * std::max(0.0, t - 0.2);
      o.grain.push_back(std::round(per_s[sp][0] * n));
      o.wall.push_back(std::round(per_s[sp][1] * n));
      o.texture.push_back(std::round(per_s[sp][2] * n));
    }
    in.onsets.push_back(o);
  }
  const auto out = analyze_run(in);
  // Counts are whole numbers of 400 or 600 grains times a rate times multiples of 2 ms: exact
  // up to the rounding of the time grid (1e-9 relative).
  EXPECT_NEAR(out.at("collision_rate_grain_s0"), 30, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_wall_s0"), 5, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_texture_s0"), 2, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_grain_s1"), 45, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_wall_s1"), 0, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_texture_s1"), 4, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_grain"), (30 * 400 + 45 * 600) / 1000.0, 1e-6);
  EXPECT_NEAR(out.at("collision_rate_texture"), (2 * 400 + 4 * 600) / 1000.0, 1e-6);
  EXPECT_NEAR(out.at("texture_frequency"), 10.0, 1e-12);  // the paper's effective frequency beside them
}

TEST(RunAnalysis, ThreeSpeciesCompareTheSmallestWithTheLargest) {
  // Species 0 = 2.4 mm (largest) in the upper half, species 1 = 1.2 mm (smallest) in the lower
  // half, species 2 = 1.8 mm everywhere: smallest against largest is fully separated (VFD 1,
  // Lacey 0) although species 2 mixes with both.
  RunInput in = base_input();
  in.mass_flux.assign(in.time.size(), 0.03);
  in.species_diameters = {0.0024, 0.0012, 0.0018};
  in.species_maps = {axial_map(in, [](int, int c) { return c >= 50 ? 400.0 : 0.0; }),
                     axial_map(in, [](int, int c) { return c < 50 ? 800.0 : 0.0; }),
                     axial_map(in, [](int, int) { return 300.0; })};
  // Radial: the smallest at the wall, the largest on the axis, the middle one evenly.
  auto radial = [&](int from, int to, double per_bin) { return uniform_radial_map(in, from, to, per_bin); };
  // Reach of the centres: w_reach = (R - r)^2 / R^2 = 0.64 (2.4 mm), 0.81 (1.2 mm): bins [0, 16)
  // and [0, 20.25). Smallest over bins [15, 20) (u from 0.6 / 0.81 to 0.8 / 0.81), largest over [0, 8).
  in.radial_maps = {radial(0, 8, 40), radial(15, 20, 80), radial(0, 18, 10)};
  const auto out = analyze_run(in);
  EXPECT_EQ(out.at("segregation_species_small"), 1);
  EXPECT_EQ(out.at("segregation_species_large"), 0);
  EXPECT_NEAR(out.at("vfd"), 1.0, 1e-12);
  EXPECT_NEAR(out.at("lacey_index"), 0.0, 1e-12);
  // <u>_small = (0.6 + 0.8) / 2 / 0.81, <u>_large = (0.32 / 2) / 0.64; exact for uniform bins.
  EXPECT_NEAR(out.at("radial_segregation"), 0.7 / 0.81 - 0.16 / 0.64, 1e-9);
  EXPECT_GT(out.at("radial_last_third_over_floor"), 20);
  EXPECT_NEAR(out.at("radial_slope"), 0.0, 1e-9);  // a steady state: no growth
  // From t = 0: the same state throughout, so no build-up, no slope from the start, no error.
  EXPECT_TRUE(std::isnan(out.at("radial_build_up_time")));
  EXPECT_NEAR(out.at("radial_slope_from_start"), 0.0, 1e-9);
  EXPECT_NEAR(out.at("radial_segregation_stderr"), 0.0, 1e-9);
  // <u> of every species, the layering control's input: the two above and the middle species
  // over bins [0, 18) of its reach 0.7225: (18 / 25 / 2) / 0.7225.
  EXPECT_NEAR(out.at("radial_u_s1"), 0.7 / 0.81, 1e-9);
  EXPECT_NEAR(out.at("radial_u_s0"), 0.16 / 0.64, 1e-9);
  EXPECT_NEAR(out.at("radial_u_s2"), 0.36 / 0.7225, 1e-9);
  // Core rho < R - 2 d_large = 1.2 mm: w < 0.04, bin 0, where no smallest grain is: share 0. Its
  // random value from the totals (400 small, 320 large grains) and each one's reach:
  // f_s = 0.04 / 0.81, f_l = 0.04 / 0.64, c_random = v_s 400 f_s / (v_s 400 f_s + v_l 320 f_l).
  EXPECT_NEAR(out.at("core_share"), 0.0, 1e-12);
  const double vs = 1.2 * 1.2 * 1.2, vl = 2.4 * 2.4 * 2.4, es = 400 * 0.04 / 0.81, el = 320 * 0.04 / 0.64;
  EXPECT_NEAR(out.at("core_share_random"), vs * es / (vs * es + vl * el), 1e-9);
  EXPECT_NEAR(out.at("core_share_over_random"), 0.0, 1e-12);
}

TEST(RunAnalysis, OneSpeciesGetsItsMeanU) {
  // A single-species control run (analysis/layering.hpp): no S_r, but <u> of its species. Grains
  // of 2.4 mm over bins [0, 16) of 25 (its whole reach, w <= 0.64): uniform, <u> = 1/2.
  RunInput in = base_input();
  in.mass_flux.assign(in.time.size(), 0.03);
  in.species_diameters = {0.0024};
  in.radial_maps = {uniform_radial_map(in, 0, 16, 40)};
  const auto out = analyze_run(in);
  EXPECT_NEAR(out.at("radial_u_s0"), 0.5, 1e-9);
  EXPECT_NEAR(out.at("radial_u_stderr_s0"), 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(out.at("radial_segregation")));
  EXPECT_TRUE(std::isnan(out.at("core_share")));
}

TEST(RunAnalysis, GrowingAxialSegregationHasAPositiveSlope) {
  // A fraction f(t) = t / 1 s of each species moves into its own half of the pipe, the rest stays
  // spread evenly: VFD(t) = f(t) exactly, so vfd_slope = 1 per s (noiseless: zero error), and
  // Lacey's M falls.
  RunInput in = base_input();
  in.mass_flux.assign(in.time.size(), 0.03);
  in.species_diameters = {0.0024, 0.0018};
  auto frac = [&](int r) { return in.time[static_cast<std::size_t>(r)]; };
  in.species_maps = {axial_map(in, [&](int r, int c) { return 400 * ((1 - frac(r)) + (c < 50 ? 2 * frac(r) : 0)); }),
                     axial_map(in, [&](int r, int c) { return 400 * ((1 - frac(r)) + (c >= 50 ? 2 * frac(r) : 0)); })};
  const auto out = analyze_run(in);
  EXPECT_NEAR(out.at("vfd_slope"), 1.0, 1e-9);
  EXPECT_NEAR(out.at("vfd_slope_stderr"), 0.0, 1e-9);
  EXPECT_NEAR(out.at("vfd_cell_width"), 1.0 / 83, 1e-12);  // cells of about D = 12 mm: 83 in 1 m
  // Last third of the window (t >= 0.2 s: rows 100..500, the last 134 of them): VFD = f = t, and
  // the floor is constant (both species together are spread evenly at every t), so the ratio is
  // <t> over those rows / floor. The floor from its definition (analysis/segregation.hpp), not from
  // the code: 400 grains of each species, 8 grains per bin of 1 cm; bin j goes to cell
  // floor(83 j / 100), so 17 cells hold 2 bins (16 grains) and 66 hold one (8 grains);
  // floor = sum_k 1/2 sqrt(2/pi) sqrt(p_k (1 - p_k) (1/400 + 1/400)), p_k = n_k / 800.
  int two = 0;
  for (int k = 0; k < 83; ++k) two += (100 * (k + 1) + 82) / 83 - (100 * k + 82) / 83 == 2 ? 1 : 0;
  ASSERT_EQ(two, 17);
  auto term = [](double n) { return 0.5 * std::sqrt(2 / std::numbers::pi * n / 800 * (1 - n / 800) * (2.0 / 400)); };
  const double floor = two * term(16) + (83 - two) * term(8);
  EXPECT_NEAR(out.at("vfd_random"), floor, 1e-9);
  double mt = 0, mt2 = 0;
  for (std::size_t r = 367; r <= 500; ++r) mt += in.time[r] / 134, mt2 += in.time[r] * in.time[r] / 134;
  EXPECT_NEAR(out.at("vfd_last_third_over_floor"), mt / floor, 1e-9);
  // Lacey: x = (1 +- f) / 2 in the two halves, P = 1/2, so s^2 = f^2 / 4; 400 + 400 grains in 83
  // cells: E[s^2] = P (1 - P) (83 - 1) / (800 - 1). Ratio = <f^2> / 4 / (82 / (4 * 799)).
  EXPECT_NEAR(out.at("lacey_last_third_over_floor"), mt2 * 799 / 82, 1e-9);
  EXPECT_LT(out.at("lacey_slope"), -3 * out.at("lacey_slope_stderr"));  // M falls as f grows
}

}  // namespace
}  // namespace pipeflow::analysis
