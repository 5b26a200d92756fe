"""The statistics of a study: intervals for proportions and medians, paired tests, Holm.

* :func:`wilson`: the Wilson score interval of a proportion (Wilson 1927), which stays inside
  [0, 1] and is sensible at 0 and n successes, unlike the normal approximation;
* :func:`bootstrap_median`: a percentile bootstrap interval of a median (Efron 1979), seeded,
  so the same data give the same interval;
* :func:`mcnemar`: McNemar's exact test of paired yes/no outcomes (a two-sided binomial test
  on the discordant pairs);
* :func:`wilcoxon`: Wilcoxon's signed-rank test of paired continuous outcomes (scipy's,
  zero differences dropped as Wilcoxon did);
* :func:`holm`: Holm's step-down correction of a family of p-values (Holm 1979).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from statistics import NormalDist

import numpy as np

__all__ = [
    "bootstrap_median",
    "holm",
    "mcnemar",
    "median_iqr",
    "scipy_available",
    "wilcoxon",
    "wilson",
]


def wilson(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of ``successes`` out of ``n`` ((0, 1) when ``n`` is 0)."""
    if n == 0:
        return 0.0, 1.0
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # the interval holds p: rounding must not put a bound on the wrong side of it
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def median_iqr(values: Sequence[float]) -> tuple[float, float, float]:
    """The median and the first and third quartiles (linear interpolation)."""
    q1, med, q3 = np.percentile(np.asarray(values, dtype=float), [25, 50, 75])
    return float(med), float(q1), float(q3)


def bootstrap_median(
    values: Sequence[float], *, confidence: float = 0.95, resamples: int = 2000, seed: int = 1
) -> tuple[float, float]:
    """A percentile bootstrap interval of the median of ``values`` (non-empty), seeded."""
    data = np.asarray(values, dtype=float)
    if len(data) == 1:
        return float(data[0]), float(data[0])
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(data), size=(resamples, len(data)))
    medians = np.median(data[picks], axis=1)
    lo, hi = np.percentile(medians, [100 * (1 - confidence) / 2, 100 * (1 + confidence) / 2])
    return float(lo), float(hi)


def mcnemar(a: Sequence[bool], b: Sequence[bool]) -> tuple[int, int, float]:
    """McNemar's exact test of paired outcomes: the discordant counts (a yes and b no, a no and
    b yes) and the two-sided p-value (1 when there is no discordant pair)."""
    yes_no = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    no_yes = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    n = yes_no + no_yes
    if n == 0:
        return yes_no, no_yes, 1.0
    k = min(yes_no, no_yes)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return yes_no, no_yes, min(1.0, 2 * tail)


def scipy_available() -> bool:
    """Whether scipy (for Wilcoxon's test) can be imported here."""
    try:
        import scipy.stats  # noqa: F401
    except ImportError:
        return False
    return True


def wilcoxon(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Wilcoxon's signed-rank test of the paired differences ``b - a``: the statistic and the
    two-sided p-value ((0, 1) when every difference is zero)."""
    from scipy.stats import wilcoxon as _wilcoxon

    diffs = [y - x for x, y in zip(a, b, strict=True)]
    if not any(diffs):
        return 0.0, 1.0
    res = _wilcoxon(diffs, zero_method="wilcox")
    return float(res.statistic), float(res.pvalue)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's adjusted p-values, in the order given."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: (pvalues[i], i))
    adjusted = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted
