"""Statistics of the evaluation: rates with Wilson intervals and paired comparisons.

Every policy runs the same seeds, so comparisons are paired: the exact McNemar test on the
episodes one policy wins and the other loses, the success difference with a bootstrap interval
of the paired differences, and mean differences of error, time and energy over the episodes
that both policies finish (a t interval of the paired differences). All from ``scipy.stats``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

__all__ = ["wilson", "mcnemar_exact", "paired_rate_difference", "paired_mean_difference",
           "paired_success"]

CONFIDENCE = 0.95


def wilson(successes, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """(rate, low, high): the success rate of a 0/1 sequence with its Wilson score interval,
    which stays inside [0, 1] and is not empty at 0/n or n/n."""
    x = np.asarray(successes, dtype=int)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    ci = stats.binomtest(int(x.sum()), int(x.size)).proportion_ci(confidence_level=confidence,
                                                                    method="wilson")
    return float(x.mean()), float(ci.low), float(ci.high)


def mcnemar_exact(a, b) -> tuple[int, int, float]:
    """(a_only, b_only, p): episodes only ``a`` succeeded on, only ``b`` succeeded on, and the
    exact (binomial) two-sided McNemar p-value of "both succeed equally often"."""
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    if a.shape != b.shape:
        raise ValueError(f"paired samples must have the same shape, got {a.shape} and {b.shape}")
    a_only, b_only = int(np.sum(a & ~b)), int(np.sum(~a & b))
    if a_only + b_only == 0:
        return 0, 0, 1.0
    return a_only, b_only, float(stats.binomtest(a_only, a_only + b_only, 0.5).pvalue)


def paired_rate_difference(a, b, confidence: float = CONFIDENCE,
                           seed: int = 0) -> tuple[float, float, float]:
    """(mean(a - b), low, high) of paired 0/1 outcomes: percentile bootstrap of the paired
    differences (scipy.stats.bootstrap, 2000 resamples, fixed seed)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return _bootstrap_mean(d, confidence, seed)


def paired_mean_difference(a, b, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """(mean(a - b), low, high) of paired values: t interval of the differences (nan below two
    pairs; a zero-width interval when all differences are equal)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    d = a - b
    if d.size < 2:
        return (float(d.mean()) if d.size else math.nan), math.nan, math.nan
    if np.ptp(d) <= 1e-12 * max(1.0, float(np.max(np.abs(d)))):  # equal up to rounding
        return float(d.mean()), float(d.mean()), float(d.mean())
    ci = stats.ttest_rel(a, b).confidence_interval(confidence_level=confidence)
    return float(d.mean()), float(ci.low), float(ci.high)


def paired_success(a: dict[int, int], b: dict[int, int], same_seeds: bool = False) -> dict:
    """Two policies' 0/1 outcomes by seed (``{seed: success}``), paired on the seeds both ran:
    ``seeds`` (sorted), each one's rate with its Wilson interval (``a_success``,
    ``b_success``), ``difference`` (mean a - b with its paired bootstrap interval), ``won`` /
    ``lost`` (episodes only a / only b succeeded on) and the exact McNemar ``p``. With
    ``same_seeds`` the two must cover the same seeds (ValueError saying how many differ); no
    common seed is a ValueError."""
    if same_seeds and set(a) != set(b):
        raise ValueError(f"the two cover different seeds ({len(set(a) ^ set(b))} differ)")
    seeds = sorted(set(a) & set(b))
    if not seeds:
        raise ValueError("no seed in common: nothing to pair")
    x, y = np.array([a[s] for s in seeds]), np.array([b[s] for s in seeds])
    won, lost, p = mcnemar_exact(x, y)
    return {"seeds": seeds, "a_success": wilson(x), "b_success": wilson(y),
            "difference": paired_rate_difference(x, y), "won": won, "lost": lost, "p": p}


def _bootstrap_mean(d: np.ndarray, confidence: float, seed: int) -> tuple[float, float, float]:
    if d.size == 0:
        return math.nan, math.nan, math.nan
    if np.all(d == d[0]):
        return float(d[0]), float(d[0]), float(d[0])
    res = stats.bootstrap((d,), np.mean, confidence_level=confidence, n_resamples=2000,
                          method="percentile", random_state=np.random.default_rng(seed))
    return float(d.mean()), float(res.confidence_interval.low), float(res.confidence_interval.high)
