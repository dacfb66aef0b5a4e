// Size segregation of a binary mixture from its per-species line number densities n_a(z), n_b(z).
//
// The bins of the map are merged into cells of about `cell_width` (default: the pipe diameter D,
// the length of a plug). In cell k, c_s(k) is the number of grains of species s and N_s their total.
//
// Volume fraction difference (paper Sec. V, Fig. 6, which does not spell the formula out; ours):
//   VFD = 1/2 sum_k | phi_a(k) / Phi_a - phi_b(k) / Phi_b | * dz_k / L
//       = 1/2 sum_k | c_a(k) / N_a - c_b(k) / N_b |
// with phi_s(k) the solid volume fraction of species s in cell k and Phi_s its pipe average (each
// species has one grain volume, so volume shares equal number shares). VFD is the total-variation
// distance between the two species' distributions along the pipe: 0 when both are spread alike
// (perfect mixing), 1 when no cell holds both (full separation).
// Finite grain numbers give VFD > 0 even for a random mixture; `vfd_random` estimates that floor:
//   E[VFD | random] ~ 1/2 sum_k sqrt(2/pi) sqrt(p_k (1 - p_k) (1/N_a + 1/N_b)),  p_k = (c_a+c_b)/(N_a+N_b).
//
// Lacey's mixing index (Lacey 1954) on number fractions x_k = c_a(k) / (c_a(k) + c_b(k)):
//   M = (s0^2 - s^2) / (s0^2 - sr^2),  s^2 = sum_k n_k (x_k - P)^2 / sum_k n_k,
//   s0^2 = P (1 - P) (fully segregated), sr^2 = P (1 - P) / <n> (random), P = N_a / (N_a + N_b),
// n_k = c_a(k) + c_b(k), <n> the mean grains per non-empty cell. M = 0 fully segregated,
// M ~ 1 randomly mixed (slightly above 1 for an ordered, perfectly even mixture).
// The variance s^2 has an exact random-mixture floor: with the cells' totals n_k fixed and the
// species labels dealt at random (hypergeometric), E[(x_k - P)^2] = P (1 - P) (N - n_k) / (n_k (N - 1)),
// so E[s^2] = P (1 - P) (C - 1) / (N - 1), C the non-empty cells, N = N_a + N_b (`lacey_variance_random`).
//
// More than two species (docs/analysis.md): every index compares the smallest species with the
// largest (size_extremes); VFD and Lacey are symmetric in the two, so they are computed in species
// order; the grains of the other species are left out.
#pragma once
#include <vector>

#include "analysis/space_time.hpp"

namespace pipeflow::analysis {

struct Segregation {
  double vfd = 0;
  double vfd_random = 0;
  double lacey = 0;
  double lacey_variance = 0;         ///< s^2 of Lacey's index
  double lacey_variance_random = 0;  ///< E[s^2] of a random mixture with the same cell totals
};

/// The two species the segregation indices compare: the smallest (first of equal minimum
/// diameters) and the largest (last of equal maximum diameters); with all diameters equal (or
/// none given), species 0 and species k - 1. `valid` is false for fewer than two species.
struct SpeciesPair {
  int small = 0, large = 1;
  bool valid = false;
};
SpeciesPair size_extremes(const std::vector<double>& diameters, int species);

/// One instant: grain counts per cell of the two species (same length).
Segregation segregation_of_counts(const std::vector<double>& a, const std::vector<double>& b);

/// Merges a row's bins into `cells` cells (bin j -> cell floor(j cells / cols)) and returns counts.
std::vector<double> cell_counts(const DensityMap& n, int row, int cells);

struct SegregationSeries {
  std::vector<double> time, vfd, vfd_random, lacey;  ///< one per row
  std::vector<double> lacey_variance, lacey_variance_random;  ///< one per row
  int cells = 0;
  double cell_width = 0;         ///< [m]
  double vfd_mean = 0, vfd_random_mean = 0, lacey_mean = 0;  ///< over rows with t >= t_start
  double vfd_final = 0;          ///< mean over the last tenth of the window
};

/// Every row of two maps of the same shape; cells of about cell_width (at least one bin).
SegregationSeries segregation_series(const DensityMap& a, const DensityMap& b, double cell_width,
                                     double t_start);

}  // namespace pipeflow::analysis
