// The per-run scalars: every name present, regimes of synthetic runs, segregation only for two species.
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace pipeflow::analysis
