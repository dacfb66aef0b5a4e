// Whether a finished run's flux can be trusted: its relative error, and whether it had settled
// over the averaging window. `pipeflow report` lists runs by these rules (docs/analysis.md "Report").
#pragma once
#include <optional>

#include "analysis/regime.hpp"

namespace pipeflow::analysis {

/// A run whose flux changed over the averaging window by more than this fraction of its mean
/// (|flux_trend_relative|, dimensionless) has not settled: its mean over the window no longer
/// describes the flux at the run's end. A round tenth, the report's rule (not a statistical test).
inline constexpr double kFluxTrendLimit = 0.1;

/// The batch-means standard error of the mean flux over |mean flux| (both in kg/s, so the ratio
/// is dimensionless); NaN when either is not finite or the mean is 0.
double relative_error(double mean, double stderr_of_mean);

/// Whether a run's flux still changes at its end: regime free_fall (the bulk still accelerates),
/// or |trend_relative| > kFluxTrendLimit (a NaN trend is no evidence either way).
bool flux_unsettled(std::optional<Regime> regime, double trend_relative);

}  // namespace pipeflow::analysis
