"""Comparing two variants of an experiment: paired by (seed, task) on the common worlds, with one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.experiments.compare_runs import compare_runs, load_runs


def _write(folder, seed: int, kept: list, last: list | None = None) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    run = {"final": {"adapted": kept}, **({"final_last": {"adapted": last}} if last is not None else {})}
    (folder / f"rbf_seed{seed}.json").write_text(json.dumps(run))


def test_differences_are_paired_by_seed_and_task(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    # two tasks x two worlds; A beats B by 1 on task 0 and by 3 on task 1 in seed 0, by 2 and 2 in seed 1
    _write(a, 0, [[1, 3], [5, 7]], [[0, 0], [0, 0]])
    _write(b, 0, [[0, 2], [2, 4]], [[1, 1], [1, 1]])
    _write(a, 1, [[2, 2], [2, 2]], [[0, 0], [0, 0]])
    _write(b, 1, [[0, 0], [0, 0]], [[1, 1], [1, 1]])
    _write(a, 7, [[9, 9], [9, 9]])  # only in A: not paired
    result = compare_runs(load_runs(a, "rbf"), load_runs(b, "rbf"))
    assert result["seeds"] == [0, 1]
    kept = result["kept"]
    assert kept["by_task"]["n"] == 4 and kept["by_task"]["mean_difference"] == pytest.approx(2.0)
    assert kept["by_seed"]["n"] == 2 and kept["by_seed"]["p"] == 0.0  # both seeds: +2 exactly
    assert kept["a_mean"] == pytest.approx(np.mean([1, 3, 5, 7, 2, 2, 2, 2]))
    assert result["last"]["by_task"]["mean_difference"] == pytest.approx(-1.0)


def test_bad_folders_and_mismatched_runs_fail_in_one_line(tmp_path):
    with pytest.raises(ConfigError, match="no rbf_seed"):
        load_runs(tmp_path, "rbf")
    a, b = tmp_path / "a", tmp_path / "b"
    _write(a, 0, [[1.0], [2.0]])
    _write(b, 1, [[1.0], [2.0]])
    with pytest.raises(ConfigError, match="no seed in both"):
        compare_runs(load_runs(a, "rbf"), load_runs(b, "rbf"))
    _write(b, 0, [[1.0], [2.0], [3.0]])
    with pytest.raises(ConfigError, match="different numbers of test tasks"):
        compare_runs(load_runs(a, "rbf"), load_runs(b, "rbf"))
    cli = [sys.executable, "-m", "ari_twin.learning.experiments.compare_runs", str(a), str(tmp_path / "none")]
    done = subprocess.run(cli, capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0 and "no rbf_seed" in done.stderr
