"""The social meta-RL entry point (tiny budget, in a subprocess) and `ari-twin run-policy` on its policy."""

from __future__ import annotations

import json
import subprocess
import sys

import imageio.v3 as iio
import pytest

from ari_twin.cli.main import main
from ari_twin.cli.policy_video import PolicyRun, load_policy_for, run_policy
from ari_twin.learning.rl.checkpoint import CheckpointError
from ari_twin.learning.rl.pearl import PEARL, PEARLConfig

TINY = {
    "experiments": ["nav-convex"],
    "sac_200_seeds": [0],
    "physics_test_tasks": 1,
    "meta": {
        "iterations": 1,
        "gradient_steps": 2,
        "train_tasks": 2,
        "test_tasks": 1,
        "tasks_per_iteration": 1,
        "meta_batch": 2,
        "context_size": 8,
        "batch_size": 8,
        "exploration_steps": 20,
        "seeds": [0],
        "conditionings": ["rbf"],
        "sac_200_updates_per_observation": 1,
        "workers": 1,
        "pearl": {"hidden": [16, 16], "encoder_hidden": [16]},
    },
}


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("meta_social")
    config = out / "tiny.json"
    config.write_text(json.dumps(TINY))
    subprocess.run(
        [sys.executable, "-m", "ari_twin.learning.experiments.meta_social", "--config", str(config), "--out", str(out)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    return out


def test_entry_point_writes_results_plots_and_a_policy(trained):
    results = json.loads((trained / "nav-convex" / "results.json").read_text())
    assert set(results["summary"]) == {"rbf", "sac_200"}
    rbf = results["summary"]["rbf"]
    assert len(rbf["posterior_mean_spread"]) == len(rbf["kl_to_prior"]) == 5  # d = 5 for navigation
    assert {"fast_return_on_paired_tasks", "physics_return_on_paired_tasks"} <= set(rbf)
    for name in ("meta_test.png", "collapse.png", "policy_rbf.pt"):
        assert (trained / "nav-convex" / name).stat().st_size > 0
    assert json.loads((trained / "config.json").read_text())["meta"]["iterations"] == 1


def test_run_policy_renders_an_episode_with_metrics(trained, tmp_path):
    policy = trained / "nav-convex" / "policy_rbf.pt"
    run = PolicyRun(checkpoint=policy, env="social-nav", exploration_steps=10, episode_steps=12)
    path, summary = run_policy(run, tmp_path / "nav.mp4")
    assert summary["steps"] == 12 and set(summary["metrics"]) >= {"success", "collision_rate", "path_length_m"}
    frames = list(iio.imiter(path))
    assert len(frames) == 12 * 5 and frames[0].shape == (448, 800 + 800, 3)


def test_a_checkpoint_of_another_environment_is_a_clear_error(trained, tmp_path, capsys):
    with pytest.raises(CheckpointError, match="trained on 'social-nav', not 'gaze'"):
        load_policy_for(trained / "nav-convex" / "policy_rbf.pt", "gaze")
    wrong = tmp_path / "wrong.pt"
    PEARL(7, 2, PEARLConfig(latent=3, hidden=(8,), encoder_hidden=(8,))).save_policy(wrong, {"env": "gaze"})
    status = main(["run-policy", str(wrong), "--env", "gaze", "--video", str(tmp_path / "x.mp4")])
    assert status == 2 and "expects 7 observations, gaze gives 996" in capsys.readouterr().err
    assert not (tmp_path / "x.mp4").exists()
