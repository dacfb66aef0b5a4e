// The averaging window of a run: its samples from t_start [s] to its end.
#pragma once

namespace pipeflow::analysis {

/// Sample times and t_start are computed in floating point, so the sample meant to open the
/// window may fall a rounding error before t_start; this much slack [s], far below any sample
/// interval, lets it in.
inline constexpr double kWindowStartSlack = 1e-12;

/// Whether a sample at time t [s] belongs to the window that opens at t_start [s].
inline bool in_window(double t, double t_start) { return t >= t_start - kWindowStartSlack; }

}  // namespace pipeflow::analysis
