"""Statistics for tables that test many segregation indices at once (docs/reproduction.md).

The per-run numbers (window means, slopes, their batch-means errors) are computed by pipeflow and
stored with every run (docs/analysis.md); this module only judges them:
- `growth_p`: the one-sided p-value of a slope over its standard error. pipeflow fits the slope
  through 10 batch means, so slope / error is Student-t with 8 degrees of freedom;
- `grows`: the rule "a slope above 3 standard errors" (its chance: GROWTH_P);
- `chance_hits`: how many of m true-null tests pass the rule by chance alone;
- `benjamini_hochberg`: which of m p-values are discoveries at false-discovery rate q;
- `above_p`: the p-value that a difference d with error e is > 0;
- `spearman`: the rank correlation, for quantities spanning orders of magnitude;
- `stratified_spearman`: the rank correlation of y with x pooled, within each group, and of y above
  its group's baseline (a confounder that moves both x and y shows in the first only);
- `combined_error`: errors of independent estimates in quadrature, and `run_error`: a run's error
  as the larger of its batch-means error and a random mixture's snapshot spread.
Tested by tests/analysis/seg_stats_test.py.
"""
import math

from scipy import stats

SIGMAS = 3.0  # standard errors a slope or a difference must exceed
BATCH_DOF = 8  # 10 batch means, a straight line through them: 10 - 2 degrees of freedom
GROWTH_P = float(stats.t.sf(SIGMAS, BATCH_DOF))  # 0.0085: the rule's chance for a true null


def finite(*xs):
    return all(x is not None and isinstance(x, (int, float)) and math.isfinite(x) for x in xs)


def growth_p(slope, stderr, dof=BATCH_DOF):
    """One-sided p of slope > 0 from slope / stderr ~ Student-t(dof); NaN if undefined."""
    if not finite(slope, stderr) or stderr <= 0:
        return float("nan")
    return float(stats.t.sf(slope / stderr, dof))


def grows(slope, stderr):
    """The growth rule: slope > SIGMAS standard errors."""
    return finite(slope, stderr) and stderr > 0 and slope > SIGMAS * stderr


def above_p(diff, stderr, dof=BATCH_DOF):
    """One-sided p of diff > 0 (same t as the slopes: the errors are batch-means errors)."""
    return growth_p(diff, stderr, dof)


def chance_hits(m, p=GROWTH_P):
    """Expected passes of m true-null tests."""
    return m * p


def benjamini_hochberg(pvalues, q=0.05):
    """Discoveries at false-discovery rate q (Benjamini & Hochberg 1995): the k smallest p-values,
    k the largest rank with p_(k) <= k q / m. NaN p-values are never discoveries and not counted in m."""
    idx = [i for i, p in enumerate(pvalues) if finite(p)]
    m = len(idx)
    order = sorted(idx, key=lambda i: pvalues[i])
    k = 0
    for rank, i in enumerate(order, start=1):
        if pvalues[i] <= rank * q / m:
            k = rank
    found = set(order[:k])
    return [i in found for i in range(len(pvalues))]


def spearman(x, y):
    """Spearman's rank correlation (ties get mean ranks) and its two-sided p; NaN below 3 pairs."""
    pairs = [(a, b) for a, b in zip(x, y) if finite(a, b)]
    if len(pairs) < 3:
        return float("nan"), float("nan")
    r = stats.spearmanr([a for a, _ in pairs], [b for _, b in pairs])
    return float(r.statistic), float(r.pvalue)


def stratified_spearman(points):
    """points: (group, baseline?, x, y). Returns (pooled, within, excess): pooled = (rho, p, n) over
    the non-baseline points; within = {group: (rho, p, n)} over each group's non-baseline points;
    excess = (rho, p, n) of y minus its group's baseline y against x. A group without a baseline
    point has no excess points; a point with a non-finite x or y takes no part."""
    def corr(pairs):
        rho, p = spearman([a for a, _ in pairs], [b for _, b in pairs])
        return rho, p, len(pairs)
    use = [(g, x, y) for g, base, x, y in points if not base and finite(x, y)]
    baseline = {g: y for g, base, _, y in points if base and finite(y)}
    within = {}
    for g in dict.fromkeys(g for g, _, _ in use):
        within[g] = corr([(x, y) for h, x, y in use if h == g])
    excess = corr([(x, y - baseline[g]) for g, x, y in use if g in baseline])
    return corr([(x, y) for _, x, y in use]), within, excess


def combined_error(*errors):
    """Errors of independent estimates in quadrature (a sum or a difference of them)."""
    return math.sqrt(sum(e * e for e in errors))


def run_error(batch_error, snapshot_spread):
    """A run's window-mean error: the larger of its batch-means error and the spread of one
    snapshot of a random mixture (a chance pattern of the initial placement can persist through
    the run, which batch means do not see; docs/reproduction.md)."""
    return max(batch_error, snapshot_spread)
