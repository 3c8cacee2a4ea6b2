"""Verdicts on D6.5's claims, from paired comparisons: reproduced, not reproduced, or reversed.

A claim "A > B" is *reproduced* when the paired difference A - B is positive with a Holm-corrected
p < 0.05, *reversed* when it is negative with p < 0.05, and *not reproduced* otherwise. Every experiment
adds its entries to one file, `results/verdicts.json` (a list of {"claim", "verdict", "statistic",
"effect", "p_value", "n"}), replacing earlier entries of the same claim.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ari_twin.base.atomic import atomic_output

ALPHA = 0.05


def verdict(comparison: dict[str, Any], claim: str) -> dict[str, Any]:
    """The verdict entry of `claim` ("A > B") from paired_comparison(A, B) with a Holm p ("p_holm")."""
    p = float(comparison.get("p_holm", comparison["p"]))
    effect = float(comparison["mean_difference"])
    outcome = "not_reproduced"
    if p < ALPHA:
        outcome = "reproduced" if effect > 0 else "reversed"
    return {
        "claim": claim,
        "verdict": outcome,
        "statistic": f"paired t = {comparison['t']:.3g} (Wilcoxon p = {comparison['p_wilcoxon']:.3g}), Holm-corrected",
        "effect": effect,
        "effect_ci95": comparison["ci95"],
        "effect_size_dz": comparison["effect_size_dz"],
        "p_value": p,
        "n": int(comparison["n"]),
    }


def update_verdicts(path: Path, entries: list[dict[str, Any]]) -> None:
    """Merge `entries` into the verdict list at `path` (same claim: replaced), atomically."""
    existing = json.loads(path.read_text()) if path.is_file() else []
    claims = {e["claim"] for e in entries}
    merged = [e for e in existing if e["claim"] not in claims] + entries
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(merged, indent=2))
