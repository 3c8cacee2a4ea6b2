"""The planner experiments' figure: both kinds of results are read, paired with the script, drawn; errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.experiments.planner_figure import against_script, plot


def write(folder, results: dict):
    folder.mkdir()
    (folder / "results.json").write_text(json.dumps(results))
    return folder


def test_both_experiments_results_are_paired_with_the_script_and_drawn(tmp_path):
    planner = write(
        tmp_path / "planner", {"run_policy": {"planner": [1.0, 2.0], "references": {"best-fixed": [0.0, 1.0]}}}
    )
    learned = write(tmp_path / "learned", {"evaluation": {"learned": [3.0, 1.0], "best-fixed": [0.0, 1.0]}})
    runs = {folder.name: against_script(folder) for folder in (planner, learned)}
    np.testing.assert_array_equal(runs["planner"][0] - runs["planner"][1], [1.0, 1.0])
    np.testing.assert_array_equal(runs["learned"][0], [3.0, 1.0])
    plot(runs, tmp_path / "figure.png")
    assert (tmp_path / "figure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_folder_without_either_result_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"no results\.json"):
        against_script(tmp_path)
    other = write(tmp_path / "other", {"summary": {}})
    with pytest.raises(ConfigError, match="neither a planning_oracle nor a rollout_policy result"):
        against_script(other)
