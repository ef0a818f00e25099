"""The small-sample verdict rules (qdp.study.verdicts): hand-checked p-values, and their error rates on simulated
null data shaped like the study's per-seed values (`pytest tests/test_verdicts.py -s` prints the tables that
docs/replication.md quotes)."""

import itertools
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as scipy_stats

from qdp.study import verdicts
from qdp.study.claims import judge

SHAPES = {  # per-seed values like the study's: final scores, skewed advice/episode counts, success rates
    "normal": lambda rng, size: rng.normal(0.5, 0.2, size),
    "skewed": lambda rng, size: rng.lognormal(0.0, 1.0, size),
    "zero-inflated": lambda rng, size: np.where(rng.random(size) < 0.6, 0.0, rng.beta(2, 5, size)),
}
TRIALS = {3: 2000, 5: 1000, 10: 300}
"""Simulated studies per seed count (n = 10 enumerates 184756 relabellings: fewer studies, each costlier)."""


def test_exact_permutation_p_by_hand():
    # 3 against 3: 20 relabellings; fully separated, the observed split is the most extreme one of 20
    assert verdicts.permutation_p([4, 5, 6], [1, 2, 3]) == pytest.approx(1 / 20)
    assert verdicts.permutation_p([1, 2, 3], [4, 5, 6]) == 1.0
    # medians tie more: a = {3, 5, 6} against {1, 2, 4} also has medians 5 and 2, so 2 of 20 splits reach 3
    assert verdicts.permutation_p([4, 5, 6], [1, 2, 3], "median") == pytest.approx(2 / 20)
    # one success among six seeds: the difference is as large in every split that puts it on a's side, C(5, 2) of 20
    assert verdicts.permutation_p([1, 0, 0], [0, 0, 0]) == pytest.approx(10 / 20)
    assert verdicts.permutation_p([0, 0, 0], [0, 0, 0]) == 1.0  # ties count as "as extreme"
    # 3 against 2 cannot reach the level: its most extreme split is 1 of C(5, 2) = 10
    assert verdicts.permutation_p([7, 8, 9], [1, 2]) == pytest.approx(1 / 10)
    # 4 against 4: of the C(8, 4) = 70 splits only the observed one gives a a sum >= 26 (the nearest, swapping
    # 4.5 and 5, gives 25.5): p = 1/70, the same as counting the splits one by one
    a, b = [5, 6, 7, 8], [1, 2, 3, 4.5]
    pooled = np.array(a + b)
    sums = [pooled[list(c)].sum() for c in itertools.combinations(range(8), 4)]
    assert verdicts.permutation_p(a, b) == pytest.approx(np.mean(np.array(sums) >= 26 - 1e-9))
    assert verdicts.permutation_p(a, b) == pytest.approx(1 / 70)


def test_monte_carlo_permutation_beyond_the_exact_limit():
    a, b = np.arange(11) + 5.0, np.arange(11.0)  # C(22, 11) = 705432 > EXACT_LIMIT: random relabellings
    p = verdicts.permutation_p(a, b, seed=1)
    assert p == verdicts.permutation_p(a, b, seed=1)  # seeded
    assert 1 / (verdicts.MC_DRAWS + 1) <= p < 0.01
    assert verdicts.permutation_p(b, a, seed=1) > 0.99


def test_gehan_p_on_censored_values_by_hand():
    # a never converged (censored at 10 episodes), b converged at 1, 2, 3: a is certainly later than every b
    assert verdicts.gehan_p([10, 10, 10], [False] * 3, [1, 2, 3], [True] * 3) == pytest.approx(1 / 20)
    assert verdicts.gehan_p([1, 2, 3], [True] * 3, [10, 10, 10], [False] * 3) == 1.0
    # a = 5 (seen), >10 (censored); b = 7 (seen), >3 (censored). Certain orders: 5 < 7, 5 < >10, >10 > 7; the rest
    # (5 vs >3, >10 vs >3, 7 vs >3) unknown. Scores: a0 -2, a1 +2, b0 0, b1 0; a's sum 0; of the 6 splits of 2 + 2,
    # the sums are 0, -2, -2, 2, 2, 0: four are >= 0
    assert verdicts.gehan_p([5, 10], [True, False], [7, 3], [True, False]) == pytest.approx(4 / 6)
    # without censoring it is the Mann-Whitney test: the same p as the permutation test of ranks
    a, b = [3.0, 9.0, 4.0, 8.0], [1.0, 2.0, 6.0, 0.5]
    ranks = pd.Series(a + b).rank().to_numpy()
    assert verdicts.gehan_p(a, [True] * 4, b, [True] * 4) == pytest.approx(verdicts.permutation_p(ranks[:4], ranks[4:]))


def test_t_and_welch_intervals_by_hand():
    mean, low, high = verdicts.t_interval([1.0, 2.0, 3.0], level=0.90)
    half = 2.919986 * 1.0 / math.sqrt(3)  # t(0.95, 2 dof) x sd 1 / sqrt(3)
    assert (mean, low, high) == (2.0, pytest.approx(2 - half, abs=1e-5), pytest.approx(2 + half, abs=1e-5))
    diff, low, high = verdicts.welch_interval([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], level=0.95)
    # equal variances 1 and sizes 3: Welch's dof = 4, se = sqrt(2/3); t(0.975, 4) = 2.776445
    assert diff == 0 and high == pytest.approx(2.776445 * math.sqrt(2 / 3), abs=1e-5) and low == -high
    assert verdicts.welch_interval([1.0, 1.0], [2.0, 2.0]) == (-1.0, -1.0, -1.0)  # no spread: zero width
    assert verdicts.equivalence(-0.05, 0.05, -0.1, 0.1) == "inside"
    assert verdicts.equivalence(0.11, 0.3, -0.1, 0.1) == "outside"
    assert verdicts.equivalence(0.05, 0.3, -0.1, 0.1) == "open"


def test_a_welch_interval_with_one_or_two_values_on_a_side_by_hand():
    # one value: that side adds no variance; the other's 1/3 (variance 1, 3 values) is the whole se, with its 2 dof
    half = 4.302653 * math.sqrt(1 / 3)  # t(0.975, 2)
    assert verdicts.welch_interval([5.0], [1.0, 2.0, 3.0], level=0.95) == (
        3.0, pytest.approx(3 - half, abs=1e-5), pytest.approx(3 + half, abs=1e-5))
    assert verdicts.welch_interval([1.0, 2.0, 3.0], [5.0], level=0.95) == (
        -3.0, pytest.approx(-3 - half, abs=1e-5), pytest.approx(-3 + half, abs=1e-5))
    # two values (variance 2, so 2/2 = 1) against three (1/3): se^2 = 4/3, dof = (4/3)^2 / (1^2/1 + (1/3)^2/2) = 32/19
    half = scipy_stats.t.ppf(0.975, 32 / 19) * math.sqrt(4 / 3)
    assert verdicts.welch_interval([1.0, 3.0], [1.0, 2.0, 3.0], level=0.95) == (
        0.0, pytest.approx(-half), pytest.approx(half))
    assert verdicts.welch_interval([1.0, 2.0, 3.0], [1.0, 3.0], level=0.95) == (
        0.0, pytest.approx(-half), pytest.approx(half))
    # the default level is the equivalence tests' 90%
    assert verdicts.welch_interval([1.0, 2.0, 4.0], [0.0, 1.0]) == verdicts.welch_interval(
        [1.0, 2.0, 4.0], [0.0, 1.0], level=0.90)


def test_the_tie_tolerance_is_relative_to_the_observed_difference():
    # a fully separated 3 against 3 is 1 of 20 at any scale: at 1e6 the relabelling's float sums and the observed
    # means differ by rounding (~1e-10), which the tolerance (1e-9 x |observed|) absorbs
    assert verdicts.permutation_p([1e6 + 0.1, 1e6 + 0.7, 1e6 + 0.3], [0.2, 0.6, 0.9]) == pytest.approx(1 / 20)
    # below 1 the tolerance is 1e-9: a split 1.5e-9 below the observed one is not a tie (half of the 6 splits put
    # the 1.5e-9 on a's side and reach the observed 0.75e-9; the others are at -0.75e-9)
    assert verdicts.permutation_p([1.5e-9, 0.0], [0.0, 0.0]) == 0.5


def test_the_monte_carlo_p_counts_the_observed_split_once():
    # 11 against 11 is drawn (C(22, 11) > EXACT_LIMIT); fully separated, only draws of the observed split itself reach
    # it, so p = (those draws + 1) / (MC_DRAWS + 1): the +1 on both sides
    a, b = np.arange(11) + 100.0, np.arange(11.0)
    masks = verdicts._splits(11, 11, 1)
    observed_draws = int((masks == (np.arange(22) < 11)).all(axis=1).sum())
    assert verdicts.permutation_p(a, b, seed=1) == (observed_draws + 1) / (verdicts.MC_DRAWS + 1)


def test_benjamini_hochberg_q_by_hand():
    # sorted 0.01, 0.03, 0.04, 0.5 of m = 4: p x m / rank = 0.04, 0.06, 0.0533, 0.5, then the running minimum from
    # the largest down: 0.04, 0.0533, 0.0533, 0.5 (in the input's order); a NaN (no test) is not in the family
    q = verdicts.fdr_q([0.01, 0.04, np.nan, 0.03, 0.5])
    assert q[[0, 1, 3, 4]] == pytest.approx([0.04, 0.16 / 3, 0.16 / 3, 0.5]) and np.isnan(q[2])
    assert np.isnan(verdicts.fdr_q([np.nan])).all()


def _claim(kind, **extra):
    return {"id": "c", "task": "t", "source": "", "kind": kind, "metric": "advice_total", "method": "a",
            "versus": "b", "text": ""} | extra


def _table(a, b, column="advice_total"):
    rows = [{"task": "t", "method": m, "seed": i, column: v, "episodes": 100, "monitoring_steps": 1}
            for m, values in (("a", a), ("b", b)) for i, v in enumerate(values)]
    return pd.DataFrame(rows)


def _studies(shape, n, shift=0.0, trials=None):
    """`trials` simulated studies of n seeds per method: a (T, n) and b (T, n), b shifted by `shift` of the
    shape's standard deviations."""
    rng = np.random.default_rng(n * 1000 + len(shape))
    draw = SHAPES[shape]
    spread = draw(np.random.default_rng(0), 100_000).std()
    trials = trials or TRIALS[n]
    return draw(rng, (trials, n)), draw(rng, (trials, n)) + shift * spread, spread


def _less_rates(shape, n, shift=0.0, statistic="mean"):
    """Fraction of studies in which the rule (judge_reading's: the one-sided permutation p at most ALPHA and the
    95% interval of the difference above 0) calls "a less than b" reproduced, and not reproduced."""
    from qdp.study.claims import _difference_ci

    a, b, _ = _studies(shape, n, shift)
    p_yes, p_no = verdicts.permutation_p(b, a, statistic), verdicts.permutation_p(a, b, statistic)

    def agrees(rows, side):  # the interval's side, checked only where the test rejected (few studies)
        out = np.zeros(len(a), bool)
        for i in np.flatnonzero(rows):
            _, low, high = _difference_ci(b[i], a[i], statistic, 200, i)
            out[i] = low > 0 if side > 0 else high < 0
        return out

    yes = agrees(p_yes <= verdicts.ALPHA, +1)
    no = agrees(p_no <= verdicts.ALPHA, -1) & ~yes
    return float(np.mean(yes)), float(np.mean(no))


def _allowance(n):
    """The simulation's own error: two standard errors of a rate of 5% over TRIALS[n] studies."""
    return 2 * math.sqrt(0.05 * 0.95 / TRIALS[n])


def test_the_simulation_applies_the_rule_judge_applies():
    a, b, _ = _studies("skewed", 5, shift=1.0, trials=40)
    for trial, (x, y) in enumerate(zip(a, b)):
        row = judge(_claim("less"), _table(x, y), reps=200, seed=0)
        p_yes, p_no = verdicts.permutation_p(y, x), verdicts.permutation_p(x, y)
        _, low, high = verdicts.welch_interval(y, x, 0.95)
        expected = ("reproduced" if p_yes <= 0.05 and low > 0 else
                    "not reproduced" if p_no <= 0.05 and high < 0 else "not enough budget/seeds to say")
        assert row["verdict"] == expected and row["p_value"] == pytest.approx(p_yes), trial


@pytest.mark.parametrize("n", [3, 5, 10])
def test_the_rules_false_reproduced_rate_on_null_data_is_at_most_5_percent(n):
    print(f"\nn = {n} seeds per method, {TRIALS[n]} simulated studies of two methods from one distribution: "
          "false 'reproduced' of 'a less than b' (mean; median for the zero-inflated shape too)")
    for shape in SHAPES:
        for statistic in ("mean", "median") if shape == "zero-inflated" else ("mean",):
            rate, _ = _less_rates(shape, n, statistic=statistic)
            print(f"  {shape:<14} {statistic:<7} {rate:.3f}")
            assert rate <= 0.05 + _allowance(n), (shape, statistic, rate)


@pytest.mark.parametrize("n", [3, 5, 10])
def test_a_close_claim_at_its_tolerance_is_rarely_called_reproduced(n):
    # b - a = tolerance exactly: "close" is false there (the null's boundary); judged as judge_reading does
    for shape in ("normal", "skewed"):
        a, b, spread = _studies(shape, n, shift=0.5)
        tol = 0.5 * spread
        inside = [verdicts.equivalence(*verdicts.welch_interval(y, x, 0.90)[1:], -tol, tol) == "inside"
                  for x, y in zip(a, b)]
        rate = float(np.mean(inside))
        print(f"\nn = {n}, {shape}: false 'close' at the tolerance {rate:.3f}")
        assert rate <= 0.05 + _allowance(n), (shape, rate)


def test_the_rule_finds_a_real_difference():
    # power on a shift of b above a (the claim "a less than b" is true), normal values
    power = {(n, shift): _less_rates("normal", n, shift)[0] for n, shift in ((3, 2.0), (5, 1.5), (10, 1.0))}
    print(f"\npower of 'a less than b', normal values, shift in standard deviations: {power}")
    assert power[(3, 2.0)] >= 0.25 and power[(5, 1.5)] >= 0.45 and power[(10, 1.0)] >= 0.45, power
    # and the wrong direction is almost never called reproduced
    assert _less_rates("normal", 5, -1.5)[0] <= 0.01


def test_the_monte_carlo_tests_draw_from_their_seed_and_default_to_seed_0():
    a, b = np.arange(11) + 1.5, np.arange(11.0)  # C(22, 11) relabellings: sampled
    p = {seed: verdicts.permutation_p(a, b, seed=seed) for seed in (0, 1, 2)}
    assert len(set(p.values())) > 1 and verdicts.permutation_p(a, b) == p[0]
    observed = [True] * 11
    g = {seed: verdicts.gehan_p(a, observed, b, observed, seed=seed) for seed in (0, 1, 2)}
    assert len(set(g.values())) > 1 and verdicts.gehan_p(a, observed, b, observed) == g[0]


def test_a_censored_bound_equal_to_an_observed_value_is_certainly_above_it():
    # i lies beyond 5 (censored), j was observed at 5: i > j is certain; two observed 5s are a tie either way
    order = verdicts._gehan_matrix(np.array([5.0, 5.0, 5.0]), np.array([False, True, True]))
    np.testing.assert_array_equal(order, [[0, 1, 1], [-1, 0, 0], [-1, 0, 0]])


def test_a_t_interval_of_two_values_has_width_and_the_default_level_is_90_percent():
    mean, low, high = verdicts.t_interval([1.0, 3.0])
    half = 6.313752 * math.sqrt(2) / math.sqrt(2)  # t(0.95, 1 dof) x sd sqrt(2) / sqrt(2)
    assert (mean, low, high) == (2.0, pytest.approx(2 - half, abs=1e-5), pytest.approx(2 + half, abs=1e-5))
    assert verdicts.t_interval([7.0]) == (7.0, 7.0, 7.0)


def test_an_interval_touching_the_margin_is_inside_and_one_touching_it_from_outside_is_open():
    assert verdicts.equivalence(-0.1, 0.1, -0.1, 0.1) == "inside"  # closed margin: its ends are inside
    assert verdicts.equivalence(0.1, 0.3, -0.1, 0.1) == "open"     # shares the upper end: not wholly outside
    assert verdicts.equivalence(-0.3, -0.1, -0.1, 0.1) == "open"   # shares the lower end


def test_gehan_reads_observed_masks_of_zeros_and_ones_as_booleans():
    # the same censoring as the hand-checked case above, its masks given as 0/1 (a CSV column, say)
    assert verdicts.gehan_p([5, 10], [1, 0], [7, 3], [1, 0]) == pytest.approx(4 / 6)
    assert verdicts.gehan_p([10, 10, 10], [0, 0, 0], [1, 2, 3], [1, 1, 1]) == pytest.approx(1 / 20)


def test_permutation_p_of_several_studies_at_once_is_each_studys_own():
    a = np.array([[4.0, 5.0, 6.0], [1.0, 2.0, 3.0], [0.0, 9.0, 1.0]])
    b = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [2.0, 2.0, 2.5]])
    batched = verdicts.permutation_p(a, b)
    assert batched.tolist() == [verdicts.permutation_p(x, y) for x, y in zip(a, b)]
    medians = verdicts.permutation_p(a, b, "median")  # each study's medians, not the medians over all of them
    assert medians.tolist() == [verdicts.permutation_p(x, y, "median") for x, y in zip(a, b)]


def test_sign_flip_p_by_hand():
    # five positive differences: only the observed pattern of the 2^5 = 32 reaches their mean
    assert verdicts.sign_flip_p([1, 2, 3, 4, 5]) == pytest.approx(1 / 32)
    assert verdicts.sign_flip_p([-1, -2, -3, -4, -5]) == 1.0
    # 3, -1, 2 (mean 4/3): of the 8 sign patterns' sums 6, 4 (the observed), 2, 0, 0, -2, -4, -6 two reach 4
    assert verdicts.sign_flip_p([3, -1, 2]) == pytest.approx(2 / 8)
    assert verdicts.sign_flip_p([1, -1]) == pytest.approx(3 / 4)  # sums 2, 0, 0, -2: three reach 0
    assert verdicts.sign_flip_p([0, 0, 0]) == 1.0  # no difference: every pattern ties
    # 20 seeds: 2^20 > EXACT_LIMIT, so MC_DRAWS random patterns, seeded, the observed one counted once
    d = np.arange(1.0, 21.0)
    assert verdicts.sign_flip_p(d, seed=1) == pytest.approx(1 / (verdicts.MC_DRAWS + 1))
    wobbly = d - 9.0  # mean 1.5 of values -8 .. 11: neither extreme
    p = {s: verdicts.sign_flip_p(wobbly, seed=s) for s in (0, 1)}
    assert p[0] != p[1] and verdicts.sign_flip_p(wobbly) == p[0] and 0.1 < p[0] < 0.5


def _paired_studies(n, shift, trials, seed_spread=1.0, noise=0.1):
    """Studies whose seeds set most of the value (as on Pendulum): a seed effect shared by both methods plus
    small per-run noise; b shifted by `shift` noise standard deviations."""
    rng = np.random.default_rng(7000 + n)
    base = rng.normal(0.0, seed_spread, (trials, n))
    return base + rng.normal(0, noise, (trials, n)), base + rng.normal(shift * noise, noise, (trials, n))


def _paired_table(a, b, seeds_b=None):
    """Per-seed final scores (every reading of one: the training tail, the last and the last 3 evaluations)."""
    rows = [{"task": "t", "method": m, "seed": s, "final_score_train": v, "final_score": v, "final_score_last3": v,
             "evaluations": 1, "episodes": 100, "monitoring_steps": 1}
            for m, values, seeds in (("a", a, range(len(a))), ("b", b, seeds_b or range(len(b))))
            for s, v in zip(seeds, values)]
    return pd.DataFrame(rows)


def _rule(p_yes, p_no, low, high):
    return ("reproduced" if p_yes <= verdicts.ALPHA and low > 0 else
            "not reproduced" if p_no <= verdicts.ALPHA and high < 0 else "not enough budget/seeds to say")


def _paired_verdict(x, y):
    """judge_reading's rule for a paired "a less than b" (x: a's seeds, y: b's, seed by seed)."""
    return _rule(verdicts.sign_flip_p(y - x), verdicts.sign_flip_p(x - y), *verdicts.t_interval(y - x, 0.95)[1:])


def _unpaired_verdict(x, y):
    return _rule(verdicts.permutation_p(y, x), verdicts.permutation_p(x, y), *verdicts.welch_interval(y, x, 0.95)[1:])


def test_the_paired_simulation_applies_the_rule_judge_applies():
    claim = _claim("less", metric="final_score", paired=True)
    for shift in (0.0, 2.0):
        a, b = _paired_studies(5, shift, 15)
        for trial, (x, y) in enumerate(zip(a, b)):
            row = judge(claim, _paired_table(x, y), reps=50)
            assert row["verdict"] == _paired_verdict(x, y), (shift, trial)
            assert row["p_value"] == pytest.approx(verdicts.sign_flip_p(y - x))


@pytest.mark.parametrize("n", [5, 10])
def test_a_paired_claim_is_rarely_wrong_on_null_data_and_sees_what_the_unpaired_rule_cannot(n):
    trials = 400
    null, shifted = _paired_studies(n, 0.0, trials), _paired_studies(n, 2.0, trials)
    false = np.mean([_paired_verdict(x, y) == "reproduced" for x, y in zip(*null)])
    power = {name: np.mean([rule(x, y) == "reproduced" for x, y in zip(*shifted)])
             for name, rule in (("paired", _paired_verdict), ("unpaired", _unpaired_verdict))}
    print(f"\nn = {n}: paired claim's false 'reproduced' {false:.3f}; power at 2 noise sd (seed sd 10x the noise): "
          f"paired {power['paired']:.2f}, unpaired {power['unpaired']:.2f}")
    assert false <= 0.05 + 2 * math.sqrt(0.05 * 0.95 / trials)
    assert power["paired"] >= 0.5 and power["unpaired"] <= 0.1


def test_a_paired_claim_pairs_by_seed_not_by_row_and_on_the_seeds_both_have():
    base = np.array([0.0, 10.0, 20.0, 30.0, 40.0, 50.0])  # the seed sets the value; b is 1 above a on each seed
    a, b = base, base[::-1][:5] + 1.0  # b's rows run seed 5 .. 1 (its seed 0 is missing)
    row = judge(_claim("less", metric="final_score", paired=True), _paired_table(a, b, seeds_b=[5, 4, 3, 2, 1]))
    assert row["seeds"] == 5 and row["verdict"] == "reproduced" and row["p_value"] == pytest.approx(1 / 32)
    assert row["ours"] == pytest.approx(1.0) and row["ci_low"] == row["ci_high"] == pytest.approx(1.0)
    assert row["reading"] == "last 10% of training episodes, paired by seed" and row["robust"] and row["paired"]
    assert row["one_seed_out"] == "untestable at 5 seeds"  # 4 left cannot reach 0.05: the verdict rests on all 5
    six = judge(_claim("less", metric="final_score", paired=True), _paired_table(base, base + 1.0))
    assert six["verdict"] == "reproduced" and six["one_seed_out"] == "holds"  # 5 left: each still 1/32
    unpaired = judge(_claim("less", metric="final_score"), _paired_table(a, b, seeds_b=[5, 4, 3, 2, 1]))
    assert unpaired["verdict"].startswith("not enough") and unpaired["reading"] == "last 10% of training episodes" \
        and not unpaired["paired"]
    # four seeds in common: the sign-flip test cannot reach 0.05 (1/16), and it asks for the 5 that could
    four = judge(_claim("less", metric="final_score", paired=True),
                 _paired_table(a[:4], a[:4] + [1.0, 1.1, 0.9, 1.2]))
    assert four["verdict"].startswith("not enough") and four["p_value"] == pytest.approx(1 / 16)
    assert four["seeds_to_decide"] == 5
    # more: a above b, the other side
    more = judge(_claim("more", metric="final_score", paired=True), _paired_table(base + 1.0, base))
    assert more["verdict"] == "reproduced" and more["ours"] == pytest.approx(1.0)
    assert judge(_claim("more", metric="final_score", paired=True),
                 _paired_table(base, base + 1.0))["verdict"] == "not reproduced"


def test_a_paired_claim_on_a_censored_metric_gives_no_verdict_where_a_seed_was_censored():
    def table(a, b):
        return pd.DataFrame([{"task": "t", "method": m, "seed": s, "convergence_first": v, "convergence": v,
                              "convergence_first_steps": 100 * v, "convergence_eval": v, "evaluations": 1,
                              "episodes": 200, "steps": 20000, "monitoring_steps": 1}
                             for m, values in (("a", a), ("b", b)) for s, v in enumerate(values)])
    claim = _claim("less", metric="convergence", paired=True)
    first = [40.0, 50.0, 60.0, 70.0, 80.0]
    row = judge(claim, table(first, [v + 3 for v in first]))
    assert row["verdict"] == "reproduced" and row["p_value"] == pytest.approx(1 / 32) and row["censored"] == 0
    censored = judge(claim, table(first, [43.0, 53.0, 63.0, 73.0, np.nan]))
    assert censored["verdict"].startswith("not enough") and censored["censored"] == 1


def _censored_studies(a_budgets, b_budgets, trials, n=10):
    """Null studies of a convergence episode: both methods' true episodes from one distribution, each seed watched
    for its own budget (uniform in the given range), unseen beyond it. Per-seed tables as judge_reading reads them."""
    rng = np.random.default_rng(int(a_budgets[0] + b_budgets[0]))
    for _ in range(trials):
        true = rng.lognormal(np.log(200), 0.7, (2, n))
        budgets = np.stack([rng.uniform(*a_budgets, n), rng.uniform(*b_budgets, n)])
        seen = np.where(true <= budgets, true, np.nan)
        yield pd.DataFrame({"method": ["a"] * n + ["b"] * n, "seed": list(range(n)) * 2,
                            "convergence_first": seen.ravel(), "episodes": budgets.ravel()})


@pytest.mark.parametrize("a_budgets, b_budgets", [((100, 200), (600, 1200)), ((600, 1200), (100, 200)),
                                                  ((100, 1200), (100, 1200))])
def test_a_convergence_claim_is_rarely_wrong_on_null_data_whatever_the_methods_budgets(a_budgets, b_budgets):
    # "a converges earlier than b" (Gehan's test over the common horizon, as judge_reading applies it) where the two
    # methods ran unequal numbers of episodes (one method's episodes longer than the other's): at most 5% false
    from qdp.study.claims import judge_reading

    claim = {"kind": "less", "method": "a", "versus": "b", "metric": "convergence_first"}
    verdict, uncut = [], []
    for table in _censored_studies(a_budgets, b_budgets, TRIALS[10]):
        verdict.append(judge_reading(claim, table, "convergence_first", "mean")["verdict"])
        a, b = (table[table["method"] == m] for m in ("a", "b"))  # Gehan's test at each seed's own budget, for contrast
        bound = [np.where(t["convergence_first"].notna(), t["convergence_first"], t["episodes"]) for t in (b, a)]
        uncut.append(verdicts.gehan_p(bound[0], b["convergence_first"].notna(), bound[1],
                                      a["convergence_first"].notna()) <= verdicts.ALPHA)
    rate = float(np.mean(np.array(verdict) == "reproduced"))
    print(f"\nn = 10, budgets a {a_budgets}, b {b_budgets}: false 'a converges earlier' {rate:.3f} over the common "
          f"horizon; {np.mean(uncut):.3f} for Gehan's p alone at each seed's own budget")
    assert rate <= 0.05 + _allowance(10), rate
