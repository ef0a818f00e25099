"""Small-sample tests that turn per-seed values into verdicts (analysis/reference/paper_claims.yaml's header).

- `permutation_p`: the one-sided permutation p-value of a difference in a statistic (mean or median) between two
  methods' seeds, exact over every relabelling when there are at most `EXACT_LIMIT` of them, else Monte Carlo
  with the (1 + k) / (1 + R) correction. Exact under the null that both methods' seeds come from one
  distribution, at any n and any shape (normal, skewed, zero-inflated): its false-"reproduced" rate is at most
  the level (tests/test_verdicts.py measures it).
- `sign_flip_p`: the paired version (two methods' values on the same seeds, `paired: true` claims): the one-sided
  p-value of the mean per-seed difference over every sign pattern of the differences (2^n; Monte Carlo beyond
  `EXACT_LIMIT`). Exact under the null that each seed's two values are exchangeable.
- `gehan_p`: the same test on right-censored values (a seed that never converged, or was still advised, lies
  beyond its bound): Gehan's score, each pair of seeds counted only where their order is certain.
- `fdr_q`: Benjamini-Hochberg q-values of a family of such p-values (many claims judged at once: the q of a
  verdict is the false-discovery rate at which it would still be called).
- `t_interval`, `welch_interval`: intervals for `value` and `close` claims, judged as equivalence tests (TOST):
  a 90% interval inside the margin is "reproduced" at the 5% level, one wholly outside it is "not reproduced";
  `equivalence_p` gives the same two answers as p-values (so that they join the family `fdr_q` controls).

Arrays in, floats out; no pandas.
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
from scipy import stats as sps

ALPHA = 0.05
"""Each one-sided test's level: a verdict is at most this likely to be wrong in its direction."""
EXACT_LIMIT = 200_000
"""Enumerate every relabelling up to this many (10 against 10 seeds: C(20, 10) = 184756, exact; 11 against 11 and
2^18 sign patterns are sampled instead)."""
CHUNK = 4_000_000
"""Values of (studies x relabellings) computed at once: many studies against 184756 relabellings go in chunks."""
MC_DRAWS = 20_000
"""Random relabellings of the Monte Carlo test beyond EXACT_LIMIT."""


@functools.lru_cache(maxsize=64)
def _splits(n_a: int, n_b: int, seed: int) -> np.ndarray:
    """Boolean (R, n_a + n_b) masks of which pooled values go to side a: every split when few, else MC_DRAWS random
    ones (the observed split is not added: the Monte Carlo p-value adds it as the +1). Read-only (cached)."""
    n = n_a + n_b
    if math.comb(n, n_a) <= EXACT_LIMIT:
        masks = np.zeros((math.comb(n, n_a), n), bool)
        for row, chosen in enumerate(itertools.combinations(range(n), n_a)):
            masks[row, list(chosen)] = True
    else:
        rng = np.random.default_rng(seed)
        order = np.argsort(rng.random((MC_DRAWS, n)), axis=1)[:, :n_a]
        masks = np.zeros((MC_DRAWS, n), bool)
        np.put_along_axis(masks, order, True, axis=1)
    masks.flags.writeable = False
    return masks


def _p_value(observed: np.ndarray, permuted: np.ndarray, exact: bool) -> np.ndarray:
    """P(permuted >= observed) per row, counting ties (with a tolerance for float sums); Monte Carlo adds the
    observed split. observed (T,), permuted (T, R)."""
    tol = 1e-9 * np.maximum(1.0, np.abs(observed))
    hits = np.sum(permuted >= (observed - tol)[:, None], axis=1)
    return hits / permuted.shape[1] if exact else (hits + 1) / (permuted.shape[1] + 1)


def _subset_medians(row: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """Median of row[mask] for every mask (R, n): the row sorted once, each mask's middle one or two ranks found
    from its running count (the same numbers as np.median of each subset, without R sorts)."""
    order = np.argsort(row, kind="stable")
    ranked, chosen = row[order], masks[:, order]
    counts = np.cumsum(chosen, axis=1)
    k = int(chosen[0].sum())
    low = np.argmax(counts >= (k + 1) // 2, axis=1)
    high = np.argmax(counts >= k // 2 + 1, axis=1)
    return (ranked[low] + ranked[high]) / 2 if k % 2 == 0 else ranked[low]


def permutation_p(a, b, statistic: str = "mean", seed: int = 0):
    """One-sided p-value of stat(a) - stat(b) > 0 under exchangeable labels. a (n_a,), b (n_b,): per-seed values,
    a float out; or a (T, n_a), b (T, n_b): T studies at once (the same relabellings for each), (T,) out."""
    one = np.ndim(a) == 1
    a, b = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(b, float))
    n_a, n_b = a.shape[1], b.shape[1]
    pooled = np.concatenate([a, b], axis=1)
    masks = _splits(n_a, n_b, seed)
    exact = masks.shape[0] == math.comb(n_a + n_b, n_a)
    if statistic == "mean":
        weights, step = masks.T.astype(float), max(1, CHUNK // masks.shape[0])
        p = np.empty(len(pooled))
        for start in range(0, len(pooled), step):  # a chunk of studies at a time (bounded memory)
            rows = pooled[start:start + step]
            sum_a = rows @ weights
            permuted = sum_a / n_a - (rows.sum(axis=1, keepdims=True) - sum_a) / n_b
            observed = a[start:start + step].mean(axis=1) - b[start:start + step].mean(axis=1)
            p[start:start + step] = _p_value(observed, permuted, exact)
    else:
        permuted = np.stack([_subset_medians(row, masks) - _subset_medians(row, ~masks) for row in pooled])
        observed = np.median(a, axis=1) - np.median(b, axis=1)
        p = _p_value(observed, permuted, exact)
    return float(p[0]) if one else p


@functools.lru_cache(maxsize=32)
def _signs(n: int, seed: int) -> np.ndarray:
    """(R, n) patterns of +1 / -1: all 2^n when at most EXACT_LIMIT, else MC_DRAWS random ones. Read-only (cached)."""
    if 2**n <= EXACT_LIMIT:
        signs = 1.0 - 2.0 * ((np.arange(2**n)[:, None] >> np.arange(n)) & 1)
    else:
        signs = np.where(np.random.default_rng(seed).random((MC_DRAWS, n)) < 0.5, -1.0, 1.0)
    signs.flags.writeable = False
    return signs


def sign_flip_p(differences, seed: int = 0) -> float:
    """One-sided p-value of mean(differences) > 0, the differences being paired (one per seed: a's value minus
    b's on that seed): the share of sign patterns whose mean is at least the observed one. Under the null each
    seed's two values are exchangeable, so each difference is as likely negated."""
    d = np.asarray(differences, float)
    signs = _signs(d.size, seed)
    exact = signs.shape[0] == 2**d.size
    return float(_p_value(np.array([d.mean()]), (signs @ d / d.size)[None, :], exact)[0])


def _gehan_matrix(values: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """(n, n) matrix: +1 where value i is certainly greater than value j, -1 where certainly smaller, else 0.
    A censored value lies beyond its bound: it is certainly greater than any observed value below its bound."""
    vi, vj = values[:, None], values[None, :]
    oi, oj = observed[:, None], observed[None, :]
    greater = oj & ((oi & (vi > vj)) | (~oi & (vi >= vj)))  # j observed, below i's value or i's bound
    return greater.astype(int) - greater.T.astype(int)


def gehan_p(a, a_observed, b, b_observed, seed: int = 0) -> float:
    """One-sided p-value that a's values are larger than b's, on right-censored data (Gehan's generalised
    Wilcoxon score, sum over pairs of +1 / -1 where the order is certain, permuted over labels).

    a, b: values, or for a censored seed its bound (the value lies beyond it); *_observed: which were observed."""
    values = np.concatenate([np.asarray(a, float), np.asarray(b, float)])
    observed = np.concatenate([np.asarray(a_observed, bool), np.asarray(b_observed, bool)])
    order = _gehan_matrix(values, observed)
    scores = order.sum(axis=1)  # each seed's (certainly above) - (certainly below) over every other seed
    masks = _splits(len(a), len(b), seed)
    exact = masks.shape[0] == math.comb(values.size, len(a))
    permuted = masks.astype(float) @ scores  # a's total score under each relabelling (the pairs within a cancel)
    return float(_p_value(np.array([scores[: len(a)].sum()], float), permuted[None, :], exact)[0])


def fdr_q(p_values) -> np.ndarray:
    """Benjamini-Hochberg q-values of the finite entries of `p_values` (one family); NaN stays NaN."""
    p = np.asarray(p_values, float)
    q = np.full(p.shape, np.nan)
    finite = np.isfinite(p)
    if finite.any():
        q[finite] = sps.false_discovery_control(p[finite], method="bh")
    return q


def t_parts(values) -> tuple[float, float, float]:
    """Mean, its standard error and degrees of freedom (n - 1); standard error 0 for one value or no spread."""
    values = np.asarray(values, float)
    if values.size < 2:
        return float(values.mean()), 0.0, 0.0
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(values.size)), float(values.size - 1)


def welch_parts(a, b) -> tuple[float, float, float]:
    """mean(a) - mean(b), its standard error and Welch-Satterthwaite degrees of freedom."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = float(a.mean() - b.mean())
    va = a.var(ddof=1) / a.size if a.size > 1 else 0.0
    vb = b.var(ddof=1) / b.size if b.size > 1 else 0.0
    if va + vb == 0:
        return diff, 0.0, 0.0
    dof = (va + vb) ** 2 / ((va**2 / (a.size - 1) if a.size > 1 else 0) + (vb**2 / (b.size - 1) if b.size > 1 else 0))
    return diff, math.sqrt(va + vb), float(dof)


def _interval(estimate: float, se: float, dof: float, level: float) -> tuple[float, float, float]:
    if se == 0:
        return estimate, estimate, estimate
    half = sps.t.ppf(0.5 + level / 2, dof) * se
    return estimate, float(estimate - half), float(estimate + half)


def t_interval(values, level: float = 0.90) -> tuple[float, float, float]:
    """Mean with a Student-t interval (n - 1 degrees of freedom); zero width for one value or no spread."""
    return _interval(*t_parts(values), level)


def welch_interval(a, b, level: float = 0.90) -> tuple[float, float, float]:
    """mean(a) - mean(b) with a Welch-t interval (Welch-Satterthwaite degrees of freedom)."""
    return _interval(*welch_parts(a, b), level)


def equivalence_p(estimate: float, se: float, dof: float, lower: float, upper: float) -> tuple[float, float]:
    """The p-values of the equivalence test's two answers: (inside, outside). 'inside' is TOST's (the larger of the
    two one-sided t-tests that the value lies above `lower` and below `upper`): at most 0.05 exactly where the 90%
    interval lies inside the margin. 'outside' is the smaller of the one-sided tests that it lies above `upper` or
    below `lower`: at most 0.05 exactly where the 90% interval lies wholly beyond one end. With no spread (se 0):
    0 or 1."""
    if se == 0:
        inside = lower <= estimate <= upper
        return (0.0, 1.0) if inside else (1.0, 0.0)
    above_lower, below_upper = sps.t.sf((estimate - lower) / se, dof), sps.t.sf((upper - estimate) / se, dof)
    return float(max(above_lower, below_upper)), float(min(1 - above_lower, 1 - below_upper))


def equivalence(low: float, high: float, lower: float, upper: float) -> str:
    """TOST on a 90% interval [low, high] against the margin [lower, upper]: 'inside', 'outside' or 'open'."""
    if lower <= low and high <= upper:
        return "inside"
    if low > upper or high < lower:
        return "outside"
    return "open"
