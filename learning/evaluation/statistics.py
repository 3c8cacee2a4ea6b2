"""Paired comparisons over seeds: mean difference, bootstrap CI, paired t and Wilcoxon, McNemar, Holm's correction.

Every comparison here is paired: a[i] and b[i] were measured on the same worlds (common random numbers),
so the test is on the differences a[i] - b[i].
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats

BOOTSTRAP_SAMPLES = 10_000


def bootstrap_ci(values: np.ndarray, seed: int = 0, level: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap confidence interval of the mean of `values` (n,)."""
    values = np.asarray(values, float)
    if values.size < 2:
        return (float(values.mean()), float(values.mean())) if values.size else (np.nan, np.nan)
    rng = np.random.default_rng(seed)
    means = values[rng.integers(0, values.size, (BOOTSTRAP_SAMPLES, values.size))].mean(axis=1)
    tail = (1 - level) / 2 * 100
    low, high = np.percentile(means, [tail, 100 - tail])
    return float(low), float(high)


def paired_comparison(a: np.ndarray, b: np.ndarray, seed: int = 0) -> dict[str, Any]:
    """a - b on paired measurements (n,): mean difference, its bootstrap 95 % CI, Cohen's d_z, paired t
    (t, p two-sided) and Wilcoxon's signed-rank p (1 where every difference is 0)."""
    difference = np.asarray(a, float) - np.asarray(b, float)
    if difference.ndim != 1 or difference.size < 2:
        raise ValueError(f"a paired comparison needs two equal-length series of >= 2 values, got {difference.shape}")
    spread = float(difference.std(ddof=1))
    low, high = bootstrap_ci(difference, seed)
    if spread == 0.0:  # every difference the same: none (p = 1) or a certain one (p = 0)
        t = float(np.sign(difference[0]) * np.inf) if difference[0] else 0.0
        p_t = p_w = 0.0 if difference[0] else 1.0
        dz = t
    else:
        dz = float(difference.mean() / spread)
        test = stats.ttest_rel(a, b)
        t, p_t = float(test.statistic), float(test.pvalue)
        p_w = float(stats.wilcoxon(difference).pvalue) if np.any(difference != 0) else 1.0
    return {
        "mean_difference": float(difference.mean()),
        "ci95": [low, high],
        "effect_size_dz": dz,
        "t": float(t),
        "p": float(p_t),
        "p_wilcoxon": p_w,
        "n": int(difference.size),
    }


def mcnemar(a: np.ndarray, b: np.ndarray) -> dict[str, Any]:
    """Exact McNemar test of paired binary outcomes (n,) (e.g. success per common episode): the discordant
    pairs (a only, b only), the difference of rates a - b and the two-sided binomial p on the discordant pairs."""
    a, b = np.asarray(a, bool), np.asarray(b, bool)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise ValueError(f"McNemar's test needs two equal-length series of outcomes, got {a.shape} and {b.shape}")
    only_a, only_b = int(np.sum(a & ~b)), int(np.sum(~a & b))
    p = float(stats.binomtest(only_a, only_a + only_b, 0.5).pvalue) if only_a + only_b else 1.0
    return {"difference": float(a.mean() - b.mean()), "only_a": only_a, "only_b": only_b, "p": p, "n": int(a.size)}


def holm_correct(tests: dict[str, dict]) -> None:
    """Add Holm's step-down adjusted p-value ("p_holm") to each of a family of tests (each with "p")."""
    ordered = sorted(tests, key=lambda k: tests[k]["p"])
    running = 0.0
    for rank, key in enumerate(ordered):
        running = max(running, min(1.0, (len(ordered) - rank) * tests[key]["p"]))
        tests[key]["p_holm"] = running


def normalised_score(value: float | np.ndarray, low: float, high: float) -> float | np.ndarray:
    """(R - R_low) / (R_high - R_low): 0 at the low reference (random), 1 at the high one (oracle)."""
    return (value - low) / (high - low)
