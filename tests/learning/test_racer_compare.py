"""racer_compare: two racer runs paired by run, from known returns."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import asdict

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.racer import EPISODE_STEPS
from ari_twin.learning.experiments.racer_compare import compare, load_run
from ari_twin.learning.experiments.racer_transfer import FINAL_EPISODES, RacerTransferConfig

CONFIG = RacerTransferConfig(tasks=2, steps_per_task=20 * EPISODE_STEPS, runs=3)
EPISODES = 2 * 20


def write_run(folder, config, returns):
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps(asdict(config)))
    (folder / "returns.json").write_text(json.dumps({k: np.asarray(v).tolist() for k, v in returns.items()}))
    return folder


def test_known_shifts_give_known_differences(tmp_path):
    base = np.random.default_rng(0).normal(300, 10, (3, EPISODES))
    shifted = base.copy()
    shifted[:, 20:] += 6.0  # the second task only: its first episode (jumpstart) and its last ones (final)
    a = write_run(tmp_path / "a", CONFIG, {"SFR-QL": shifted, "random": base})
    b = write_run(tmp_path / "b", CONFIG, {"SFR-QL": base, "QL": base + 1.0})
    result = compare(*load_run(a), *load_run(b))
    assert result["runs"] == 3
    assert set(result["final_return"]) == {"SFR-QL - SFR-QL", "SFR-QL - QL"}  # the reference is left out
    same = {key: result[key]["SFR-QL - SFR-QL"] for key in ("mean_return", "jumpstart", "final_return")}
    assert same["mean_return"]["mean_difference"] == pytest.approx(3.0)
    assert same["jumpstart"]["mean_difference"] == pytest.approx(6.0)  # jumpstart is task 2's first episode
    assert same["final_return"]["mean_difference"] == pytest.approx(3.0)  # one of the two tasks' last episodes
    assert same["final_return"]["p"] == 0.0  # the same shift in every run
    final = result["final_return"]["SFR-QL - QL"]
    assert final["mean_difference"] == pytest.approx(6.0 / 2 - 1.0)  # QL is the base plus 1
    assert final["b_mean"] == pytest.approx(base.reshape(3, 2, 20)[:, :, -FINAL_EPISODES:].mean() + 1.0)
    assert final["p_holm"] >= final["p"]


def test_runs_of_other_tasks_or_too_few_runs_are_refused(tmp_path):
    returns = {"QL": np.zeros((3, EPISODES))}
    a = write_run(tmp_path / "a", CONFIG, returns)
    b = write_run(tmp_path / "b", RacerTransferConfig(tasks=2, steps_per_task=20 * EPISODE_STEPS, seed=1), returns)
    with pytest.raises(ConfigError, match="differ in seed"):
        compare(*load_run(a), *load_run(b))
    one = write_run(tmp_path / "one", CONFIG, {"QL": np.zeros((1, EPISODES))})
    with pytest.raises(ConfigError, match="at least 2 runs"):
        compare(*load_run(a), *load_run(one))
    with pytest.raises(ConfigError, match="not a finished racer_transfer run"):
        load_run(tmp_path)


def test_command_line_prints_json_and_names_a_bad_folder(tmp_path):
    base = np.random.default_rng(1).normal(300, 10, (3, EPISODES))
    a = write_run(tmp_path / "a", CONFIG, {"QL": base + 2.0})
    b = write_run(tmp_path / "b", CONFIG, {"QL": base})
    module = "ari_twin.learning.experiments.racer_compare"
    figure = tmp_path / "within_task.png"
    command = [sys.executable, "-m", module, str(a), str(b), "--plot", str(figure)]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    assert json.loads(done.stdout)["mean_return"]["QL - QL"]["mean_difference"] == pytest.approx(2.0)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    failed = subprocess.run([sys.executable, "-m", module, str(a), str(tmp_path)], capture_output=True, text=True)
    assert failed.returncode == 2 and "no config.json or returns.json" in failed.stderr
