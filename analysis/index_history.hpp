// A segregation index followed from the first sample (docs/analysis.md, "Index series from t = 0").
//
// Every run starts from a uniform placement (engine/init.cpp), so an index such as S_r starts near
// its random-mixture value and builds up to a level it then holds or drifts from. The averaging
// window [t_start, end] alone sees only that level; a referee also needs how fast it came and
// whether it still moves:
//   - the window's mean with its batch-means standard error (analysis/batch_means);
//   - the least-squares slope over the window and the slope over the whole run, each with its
//     batch-means error (analysis/growth, batch_trend);
//   - the build-up time t_b [s]: the series cut into short batches of 1/100 of its samples
//     (at least 2 each), X_0 the first batch's mean, X_w the window's mean; t_b is the mean time of
//     the first batch whose mean has gone past X_0 + (1 - 1/e) (X_w - X_0), the e-folding time of
//     an exponential approach. Undefined (NaN) unless |X_w - X_0| exceeds 3 standard deviations
//     of the short batches' means in the window: a level that noise could give has no build-up.
// "Grows" (docs/reproduction.md): a slope above 3 of its standard errors (`grows`).
#pragma once
#include <vector>

#include "analysis/batch_means.hpp"
#include "analysis/growth.hpp"

namespace pipeflow::analysis {

struct IndexHistory {
  MeanEstimate window;        ///< mean over t >= t_start
  Trend window_trend;         ///< slope over t >= t_start [unit per s]
  Trend start_trend;          ///< slope over the whole series [unit per s]
  double build_up_time = 0;   ///< [s] from t = 0; NaN where unresolved
};

/// Non-finite values are skipped; the series must be ordered in time.
IndexHistory index_history(const std::vector<double>& time, const std::vector<double>& value, double t_start);

/// Standard errors a slope must exceed to count as growth. With the 10 batches of batch_trend the
/// ratio slope / error is Student-t with 8 degrees of freedom: chance passes it with p = 0.0085.
inline constexpr double kGrowthSigmas = 3.0;

/// The slope exceeds kGrowthSigmas standard errors (false where the error is undefined).
bool grows(const Trend& t);

}  // namespace pipeflow::analysis
