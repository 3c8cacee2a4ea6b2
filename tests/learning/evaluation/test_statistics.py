"""Paired statistics: known values, the degenerate cases, Holm's correction and normalisation."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest
from scipy import stats

from ari_twin.learning.evaluation.statistics import (
    bootstrap_ci,
    holm_correct,
    mcnemar,
    normalised_score,
    paired_comparison,
)


def test_holm_correction_known_values():
    tests = {"a": {"p": 0.01}, "b": {"p": 0.04}, "c": {"p": 0.03}}
    holm_correct(tests)
    # sorted p 0.01, 0.03, 0.04 -> 3 x 0.01, max(0.03, 2 x 0.03), max(0.06, 1 x 0.04)
    assert [tests[k]["p_holm"] for k in "acb"] == pytest.approx([0.03, 0.06, 0.06])


def test_paired_comparison_is_the_test_on_the_differences():
    rng = np.random.default_rng(0)
    b = rng.normal(0, 10, 12)  # large world noise shared by both methods
    a = b + 1.0 + rng.normal(0, 0.3, 12)
    result = paired_comparison(a, b)
    d = a - b
    assert result["mean_difference"] == pytest.approx(d.mean())
    assert result["t"] == pytest.approx(d.mean() / (d.std(ddof=1) / np.sqrt(12)))
    assert result["p"] == pytest.approx(stats.ttest_1samp(d, 0).pvalue)
    assert result["p"] < 1e-6 and result["p_wilcoxon"] < 0.001  # unpaired, the shared noise would hide it
    assert stats.ttest_ind(a, b).pvalue > 0.5
    assert result["ci95"][0] < d.mean() < result["ci95"][1] and result["ci95"][0] > 0
    assert result["effect_size_dz"] == pytest.approx(d.mean() / d.std(ddof=1))
    assert result["n"] == 12


def test_paired_comparison_degenerate_and_bad_inputs():
    same = paired_comparison(np.ones(5), np.ones(5))
    assert (same["p"], same["p_wilcoxon"], same["mean_difference"]) == (1.0, 1.0, 0.0)
    shifted = paired_comparison(np.ones(5) * 2, np.ones(5))
    assert shifted["p"] == 0.0 and shifted["t"] == np.inf
    with pytest.raises(ValueError, match="two equal-length"):
        paired_comparison(np.ones(1), np.ones(1))


def test_bootstrap_interval_covers_the_mean_and_shrinks_with_n():
    rng = np.random.default_rng(1)
    small, large = rng.normal(3, 1, 10), rng.normal(3, 1, 1000)
    lo_s, hi_s = bootstrap_ci(small)
    lo_l, hi_l = bootstrap_ci(large)
    assert lo_s < small.mean() < hi_s and lo_l < 3.0 < hi_l
    assert hi_l - lo_l < (hi_s - lo_s) / 5
    assert bootstrap_ci(small, seed=4) == bootstrap_ci(small, seed=4)


def test_normalised_score_is_0_at_random_and_1_at_the_oracle():
    assert normalised_score(-5.0, -5.0, 15.0) == 0.0
    assert normalised_score(15.0, -5.0, 15.0) == 1.0
    assert normalised_score(5.0, -5.0, 15.0) == pytest.approx(0.5)


def test_verdicts_follow_direction_and_corrected_p_and_merge_by_claim(tmp_path):
    from ari_twin.learning.evaluation.verdicts import update_verdicts, verdict

    rng = np.random.default_rng(3)
    base = rng.normal(0, 5, 10)
    up = paired_comparison(base + 2 + rng.normal(0, 0.5, 10), base)
    down = paired_comparison(base - 2 + rng.normal(0, 0.5, 10), base)
    flat = paired_comparison(base + rng.normal(0, 0.5, 10), base)
    assert verdict(up, "A > B")["verdict"] == "reproduced"
    assert verdict(down, "A > B")["verdict"] == "reversed"
    assert verdict(flat, "A > B")["verdict"] == "not_reproduced"
    assert verdict({**up, "p_holm": 0.2}, "A > B")["verdict"] == "not_reproduced"
    path = tmp_path / "verdicts.json"
    update_verdicts(path, [verdict(up, "A > B"), verdict(flat, "C > D")])
    update_verdicts(path, [verdict(down, "A > B")])
    import json

    entries = json.loads(path.read_text())
    assert [e["claim"] for e in entries] == ["C > D", "A > B"] and entries[1]["verdict"] == "reversed"
    assert set(entries[0]) >= {"claim", "verdict", "statistic", "effect", "p_value", "n"}


def test_mcnemar_known_values():
    a = np.array([1, 1, 1, 1, 1, 1, 0, 0, 1, 0], bool)
    b = np.array([0, 0, 0, 0, 0, 1, 0, 0, 1, 1], bool)
    result = mcnemar(a, b)  # 5 pairs where only a succeeds, 1 where only b does
    assert (result["only_a"], result["only_b"], result["n"]) == (5, 1, 10)
    assert result["difference"] == pytest.approx(0.4)
    assert result["p"] == pytest.approx(2 * (1 + 6) / 64)  # two-sided binomial(6, 1/2): P(X <= 1) doubled
    assert mcnemar(a, a)["p"] == 1.0
    with pytest.raises(ValueError, match="equal-length"):
        mcnemar(a, b[:3])
