#!/usr/bin/python3
"""scripts/seg_stats.py on synthetic inputs with known answers: the Student-t chance of the growth
rule against a simulation of the very fit pipeflow makes (10 batch means, a least-squares line),
Benjamini-Hochberg against hand-ranked cases and its false-discovery rate on simulated nulls,
Spearman against hand-computed ranks (and split by a confounding group), the error combinations."""
import math
import os
import random
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import seg_stats  # noqa: E402


def batch_slope(y, batches=10):
    """The slope and error pipeflow's batch_trend computes (analysis/growth.cpp), written out again
    here from its definition: a line through the batch means, the fit's ordinary error."""
    per = len(y) // batches
    t = [(b * per + (per - 1) / 2) for b in range(batches)]
    v = [sum(y[b * per:(b + 1) * per]) / per for b in range(batches)]
    mt, mv = sum(t) / batches, sum(v) / batches
    sxx = sum((a - mt) ** 2 for a in t)
    slope = sum((a - mt) * (b - mv) for a, b in zip(t, v)) / sxx
    ss = sum((b - mv - slope * (a - mt)) ** 2 for a, b in zip(t, v))
    return slope, math.sqrt(ss / (batches - 2) / sxx)


class GrowthRule(unittest.TestCase):
    def test_chance_is_the_student_tail(self):
        # P(T_8 > 3) = 0.00854 (tables of Student's t), not the normal 0.00135.
        self.assertAlmostEqual(seg_stats.GROWTH_P, 0.00854, places=5)
        # 20,000 white-noise series of 200 samples through the batch fit: expected 171 hits
        # (binomial sd 13), accepted within 4 sd; the normal tail (27) would be 11 sd off.
        rng = random.Random(26)
        n = 20000
        hits = sum(seg_stats.grows(*batch_slope([rng.gauss(0, 1) for _ in range(200)])) for _ in range(n))
        expected = n * seg_stats.GROWTH_P
        self.assertLess(abs(hits - expected), 4 * math.sqrt(expected))
        self.assertAlmostEqual(seg_stats.chance_hits(72), 72 * seg_stats.GROWTH_P)

    def test_p_values_and_edges(self):
        self.assertAlmostEqual(seg_stats.growth_p(3.0, 1.0), seg_stats.GROWTH_P)
        self.assertAlmostEqual(seg_stats.growth_p(0.0, 1.0), 0.5)
        self.assertTrue(math.isnan(seg_stats.growth_p(1.0, 0.0)))
        self.assertTrue(math.isnan(seg_stats.growth_p(float("nan"), 1.0)))
        self.assertTrue(seg_stats.grows(3.01, 1.0))
        self.assertFalse(seg_stats.grows(2.99, 1.0))
        self.assertFalse(seg_stats.grows(-5.0, 1.0))
        self.assertFalse(seg_stats.grows(1.0, None))


class BenjaminiHochberg(unittest.TestCase):
    def test_hand_ranked(self):
        # m = 5, q = 0.05: thresholds 0.01, 0.02, 0.03, 0.04, 0.05. Sorted p: 0.001 (<= 0.01),
        # 0.015 (<= 0.02), 0.035 (> 0.03), 0.039 (<= 0.04), 0.5: the largest passing rank is 4, so
        # the first four are discoveries although 0.035 misses its own threshold.
        p = [0.039, 0.5, 0.001, 0.035, 0.015]
        self.assertEqual(seg_stats.benjamini_hochberg(p), [True, False, True, True, True])
        self.assertEqual(seg_stats.benjamini_hochberg([0.2, 0.3]), [False, False])
        # NaN is neither a discovery nor a test: m = 1 here.
        self.assertEqual(seg_stats.benjamini_hochberg([0.04, float("nan")]), [True, False])

    def test_false_discovery_rate_on_nulls(self):
        # 900 null tests (uniform p) and 100 true effects (p = 1e-6): the share of nulls among the
        # discoveries, averaged over 200 trials, is at most q m0 / m = 0.045 (the theorem's bound);
        # accepted below 0.045 plus 4 standard errors of that average (about 0.004 each).
        rng = random.Random(5)
        fdp = []
        for _ in range(200):
            p = [rng.random() for _ in range(900)] + [1e-6] * 100
            found = seg_stats.benjamini_hochberg(p)
            d = sum(found)
            fdp.append(sum(found[:900]) / d if d else 0.0)
        mean = sum(fdp) / len(fdp)
        sd = math.sqrt(sum((x - mean) ** 2 for x in fdp) / (len(fdp) - 1))
        self.assertLess(mean, 0.045 + 4 * sd / math.sqrt(len(fdp)))
        self.assertGreater(mean, 0.0)  # it does let some nulls through: the rule is not Bonferroni


class Spearman(unittest.TestCase):
    def test_hand_ranks(self):
        # A monotone relation over 100x is rank correlation 1 whatever its shape.
        x = [1.5, 3, 10, 40, 150]
        self.assertAlmostEqual(seg_stats.spearman(x, [math.log(v) for v in x])[0], 1.0)
        self.assertAlmostEqual(seg_stats.spearman(x, [-v ** 3 for v in x])[0], -1.0)
        # Ranks x: 1 2 3 4 5, y: 2 1 4 3 5: sum d^2 = 4, rho = 1 - 6 * 4 / (5 * 24) = 0.8.
        self.assertAlmostEqual(seg_stats.spearman([1, 2, 3, 4, 5], [20, 10, 40, 30, 50])[0], 0.8)
        # Ties get mean ranks: x = 1, 2, 2, 3 -> 1, 2.5, 2.5, 4 against y = 1, 2, 3, 4: the Pearson
        # correlation of the ranks, 4.5 / sqrt(4.5 * 5) = 0.9487.
        self.assertAlmostEqual(seg_stats.spearman([1, 2, 2, 3], [1, 2, 3, 4])[0], 4.5 / math.sqrt(4.5 * 5), places=4)
        self.assertTrue(math.isnan(seg_stats.spearman([1, 2], [3, 4])[0]))


class Errors(unittest.TestCase):
    def test_quadrature_and_run_error(self):
        self.assertAlmostEqual(seg_stats.combined_error(0.003, 0.004), 0.005)
        self.assertAlmostEqual(seg_stats.combined_error(0.003, 0.004, 0.012), 0.013)
        self.assertEqual(seg_stats.run_error(0.01, 0.02), 0.02)
        self.assertEqual(seg_stats.run_error(0.03, 0.02), 0.03)


class StratifiedSpearman(unittest.TestCase):
    def test_a_confounder_shows_only_in_the_pooled_correlation(self):
        # y is its group's level plus an offset whose ranks against x, within a group, are the
        # permutation 1 4 6 7 8 5 3 2 (sum of squared rank differences 84 = n(n^2 - 1)/6 for n = 8:
        # rho = 0 exactly); x rises with the group as the collision ratios rise with the size ratio.
        # Pooled, the group levels make rho high; within each group and above each group's baseline
        # it is 0 (above the baselines every group holds the same offsets, so the groups add nothing).
        perm = (1, 4, 6, 7, 8, 5, 3, 2)
        pts = []
        for g, level in enumerate((0.1, 0.2, 0.3, 0.4)):
            pts.append((g, True, float("nan"), level))
            pts += [(g, False, 10 ** g * (1 + i / 8), level + 0.001 * perm[i]) for i in range(8)]
        pooled, within, excess = seg_stats.stratified_spearman(pts)
        self.assertEqual(pooled[2], 32)
        self.assertGreater(pooled[0], 0.9)
        self.assertEqual(sorted(within), [0, 1, 2, 3])
        for rho, _, n in within.values():
            self.assertEqual(n, 8)
            self.assertAlmostEqual(rho, 0.0, places=12)
        self.assertEqual(excess[2], 32)
        self.assertAlmostEqual(excess[0], 0.0, places=12)

    def test_a_dependence_within_groups_is_found_in_each(self):
        # Within each group y rises strictly with x: rho = 1 there; above a baseline higher than
        # every point of its group the excess is negative but still rank-ordered by x within groups.
        pts = [("a", True, float("nan"), 1.0), ("b", True, float("nan"), 5.0)]
        pts += [("a", False, x, 0.1 * x) for x in (1, 2, 3, 4)]
        pts += [("b", False, x, 0.1 * x) for x in (5, 6, 7, 8)]
        pts += [("b", False, float("nan"), 9.0)]  # no x: takes no part
        pooled, within, excess = seg_stats.stratified_spearman(pts)
        self.assertEqual(pooled[:1] + pooled[2:], (1.0, 8))
        self.assertEqual({g: (rho, n) for g, (rho, _, n) in within.items()}, {"a": (1.0, 4), "b": (1.0, 4)})
        # y - baseline: a: -0.9 ... -0.6 at x 1-4, b: -4.5 ... -4.2 at x 5-8, so the ranks reverse.
        self.assertLess(excess[0], 0)
        self.assertEqual(excess[2], 8)

    def test_a_group_without_baseline_has_no_excess_points(self):
        pts = [("a", False, x, x) for x in (1, 2, 3)]
        pooled, within, excess = seg_stats.stratified_spearman(pts)
        self.assertEqual(pooled[2], 3)
        self.assertEqual(excess[2], 0)
        self.assertTrue(math.isnan(excess[0]))


if __name__ == "__main__":
    unittest.main()
