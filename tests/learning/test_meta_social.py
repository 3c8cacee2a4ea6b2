"""The social meta-RL entry point (tiny budget, in a subprocess) and `ari-twin run-policy` on its policy."""

from __future__ import annotations

import json
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest

from ari_twin.base.checkpoint import CheckpointError
from ari_twin.cli.main import main
from ari_twin.cli.policy_runs import PolicyRun, record_video, score
from ari_twin.learning.evaluation.policies import load_pearl
from ari_twin.learning.rl.pearl import PEARL, PEARLConfig

TINY = {
    "experiments": ["nav-convex"],
    "sac_200_seeds": [0, 1],
    "physics_test_tasks": 1,
    "meta": {
        "iterations": 1,
        "gradient_steps": 2,
        "train_tasks": 2,
        "test_tasks": 3,
        "tasks_per_iteration": 1,
        "meta_batch": 2,
        "context_size": 8,
        "batch_size": 8,
        "exploration_steps": 20,
        "evaluation_worlds": 2,
        "validation_tasks": 2,
        "prior_worlds": 1,
        "seeds": [0, 1],
        "conditionings": ["rbf"],
        "sac_200_updates_per_observation": 1,
        "workers": 1,
        "pearl": {"hidden": [16, 16], "encoder_hidden": [16]},
    },
}


def _run(module: str, *args: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", f"ari_twin.learning.experiments.{module}", *args]
    return subprocess.run(command, check=True, capture_output=True, text=True, timeout=600)


def _meta_social(out, *extra: str) -> subprocess.CompletedProcess:
    """The tiny meta_social run in `out`, with the references of the fixture; its verdicts and best policies
    go to `out`/verdicts.json and `out`/checkpoints, the defaults (never the repository's results/)."""
    references = str(out / "headroom" / "references.json")
    common = ["--config", str(out / "tiny.json"), "--references", references]
    return _run("meta_social", *common, "--out", str(out), *extra)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("meta_social")
    small = {"--families": "nav-convex", "--test-tasks": "3", "--selection-worlds": "2", "--evaluation-worlds": "2"}
    _run("headroom", *[part for flag in small.items() for part in flag], "--out", str(out / "headroom"))
    (out / "tiny.json").write_text(json.dumps(TINY))
    _meta_social(out)
    return out


def test_entry_point_writes_results_comparisons_verdicts_and_a_policy(trained):
    results = json.loads((trained / "nav-convex" / "results.json").read_text())
    summary = results["summary"]
    assert {"rbf", "sac_200", "oracle"} <= set(summary)
    assert set(summary["references"]) == {"still", "random", "best-fixed", "best-per-task", "go-to-goal:1"}
    rbf = summary["rbf"]
    assert rbf["seeds"] == 2 and len(rbf["posterior"]) == 2
    assert set(rbf["posterior"][0]) == {"effective_rank", "first_axis_share", "task_r2", "latent", "tasks"}
    assert (
        rbf["kept"]["updates"] == [2, 2] and rbf["kept"]["by_task"]["mean_difference"] == 0.0
    )  # one point: the last kept
    oracle = summary["oracle"]["return_mean"]
    assert summary["oracle"]["normalised"] == pytest.approx(1.0) and summary["oracle_return"] == pytest.approx(oracle)
    assert any("RBF-PEARL > best-fixed" in claim for claim in results["comparisons"])
    verdicts = json.loads((trained / "verdicts.json").read_text())
    assert {v["verdict"] for v in verdicts} <= {"reproduced", "not_reproduced", "reversed"}
    assert {v["claim"] for v in verdicts} == set(results["comparisons"])
    for name in ("meta_test.png", "runs/policy_rbf_seed1.pt", "runs/rbf_seed1.json", "runs/oracle_seed0.json"):
        assert (trained / "nav-convex" / name).stat().st_size > 0
    index = json.loads((trained / "checkpoints" / "checkpoints.json").read_text())
    best = max(
        (0, 1),
        key=lambda s: np.mean(
            json.loads((trained / "nav-convex" / "runs" / f"rbf_seed{s}.json").read_text())["final"]["adapted"]
        ),
    )
    assert index["nav_rbf_pearl.pt"]["seed"] == best and (trained / "checkpoints" / "nav_rbf_pearl.pt").is_file()
    assert json.loads((trained / "config.json").read_text())["meta"]["iterations"] == 1


def test_a_rerun_resumes_from_the_finished_jobs_and_analyse_only_trains_nothing(trained):
    before = (trained / "nav-convex" / "runs" / "rbf_seed0.json").stat().st_mtime_ns
    assert "6 of 6 jobs already done; running 0" in _meta_social(trained).stdout
    assert (trained / "nav-convex" / "runs" / "rbf_seed0.json").stat().st_mtime_ns == before
    (trained / "nav-convex" / "runs" / "sac_200_seed1.json").unlink()
    assert "5 of 6 jobs already done; running 0" in _meta_social(trained, "--analyse-only").stdout
    summary = json.loads((trained / "nav-convex" / "results.json").read_text())["summary"]
    assert summary["sac_200"]["seeds"] == 1 and summary["rbf"]["seeds"] == 2


def test_run_policy_renders_an_episode_with_metrics(trained, tmp_path):
    policy = trained / "checkpoints" / "nav_rbf_pearl.pt"
    run = PolicyRun(checkpoint=policy, env="social-nav", exploration_steps=10, episode_steps=12)
    path, summary = record_video(run, tmp_path / "nav.mp4")
    assert summary["steps"] == 12 and set(summary["metrics"]) >= {"success", "collision_rate", "path_length_m"}
    frames = list(iio.imiter(path))
    assert len(frames) == 12 * 5 and frames[0].shape == (448, 800 + 800, 3)


def test_a_checkpoint_of_another_environment_is_a_clear_error(trained, tmp_path, capsys):
    with pytest.raises(CheckpointError, match="trained on 'social-nav', not 'gaze'"):
        load_pearl(trained / "checkpoints" / "nav_rbf_pearl.pt", "gaze")
    wrong = tmp_path / "wrong.pt"
    PEARL(7, 2, PEARLConfig(latent=3, hidden=(8,), encoder_hidden=(8,))).save_policy(wrong, {"env": "gaze"})
    status = main(["run-policy", str(wrong), "--env", "gaze", "--video", str(tmp_path / "x.mp4")])
    assert status == 2 and "expects 7 observations, gaze gives 996" in capsys.readouterr().err
    assert not (tmp_path / "x.mp4").exists()


def test_run_policy_scores_a_checkpoint_and_references_on_the_same_worlds(trained, capsys):
    policy = trained / "checkpoints" / "nav_rbf_pearl.pt"
    status = main(["run-policy", str(policy), "--env", "social-nav", "--episodes", "3", "--seed", "7", "--json"])
    assert status == 0
    learned = json.loads(capsys.readouterr().out)
    assert [set(e) for e in learned["episodes"]] == [{"seed", "return", "reward_components", "metrics"}] * 3
    assert learned["mean_return"] == pytest.approx(sum(e["return"] for e in learned["episodes"]) / 3)
    assert learned["family"] == "nav-convex" and len(learned["z"]) == 5
    for name in ("still", "best-fixed", "go-to-goal"):
        assert (
            main(["run-policy", "--scripted", name, "--env", "social-nav", "--episodes", "3", "--seed", "7", "--json"])
            == 0
        )
        reference = json.loads(capsys.readouterr().out)
        assert [e["seed"] for e in reference["episodes"]] == [e["seed"] for e in learned["episodes"]]
        assert reference["task"] == learned["task"]
    again = score(PolicyRun(env="social-nav", checkpoint=policy, seed=7), 3)
    assert again["mean_return"] == learned["mean_return"]  # same seed, same result


def test_run_policy_needs_exactly_one_policy(tmp_path, capsys):
    assert main(["run-policy", "--env", "gaze", "--episodes", "1"]) == 2
    assert "give a CHECKPOINT or --scripted NAME" in capsys.readouterr().err
    assert main(["run-policy", "--env", "gaze", "--scripted", "dance"]) == 2
    assert "unknown scripted policy 'dance'" in capsys.readouterr().err
    assert main(["run-policy", "--env", "gaze", "--scripted", "still", "--family", "nav-convex"]) == 2
    assert "no reward family 'nav-convex' for gaze" in capsys.readouterr().err


def test_kept_policies_are_compared_with_the_last_ones_by_seed_and_task():
    from ari_twin.learning.experiments.meta_social import kept_against_last

    kept = [{"adapted": [[1.0, 3.0], [5.0, 5.0]], "updates": 10}, {"adapted": [[0.0, 0.0], [2.0, 2.0]], "updates": 30}]
    last = [{"adapted": [[0.0, 0.0], [4.0, 4.0]], "updates": 40}, {"adapted": [[0.0, 0.0], [0.0, 0.0]], "updates": 40}]
    result = kept_against_last(kept, last)
    assert result["updates"] == [10, 30] and result["last_return_mean"] == pytest.approx(1.0)
    assert result["by_seed"]["mean_difference"] == pytest.approx(1.25)  # seed means 3.5 - 2 and 1 - 0
    by_task = result["by_task"]  # task means 2 - 0, 5 - 4, 0 - 0, 2 - 0
    assert by_task["mean_difference"] == pytest.approx(1.25) and by_task["n"] == 4
    assert kept_against_last(kept[:1], last[:1])["by_seed"] is None


def test_each_family_has_its_reward_scale_unless_one_is_given_for_all():
    from ari_twin.learning.experiments.meta_social import SocialMetaConfig, _meta

    assert _meta(SocialMetaConfig(), "nav-convex").pearl.reward_scale == 5.0
    assert _meta(SocialMetaConfig(), "gaze-mlp").pearl.reward_scale == 1.0
    given = SocialMetaConfig(reward_scale=2.5)
    assert {_meta(given, name).pearl.reward_scale for name in ("nav-convex", "gaze-mlp")} == {2.5}
    with pytest.raises(ValueError, match="reward_scale"):
        SocialMetaConfig(reward_scale=0.0).validate()


def test_a_published_policy_of_another_family_is_kept_unless_beaten(tmp_path):
    from ari_twin.learning.experiments.meta_social import publish_best_policy

    runs = tmp_path / "nav-convex" / "runs"
    runs.mkdir(parents=True)
    for seed in (0, 1):
        (runs / f"policy_rbf_seed{seed}.pt").write_bytes(bytes([seed]))
    folder = tmp_path / "published"
    folder.mkdir()
    variant = {"family": "nav-convex-robot-frame", "seed": 1, "mean_return": -38.0}
    (folder / "checkpoints.json").write_text(json.dumps({"nav_rbf_pearl.pt": variant}))
    (folder / "nav_rbf_pearl.pt").write_bytes(b"variant")
    publish_best_policy(tmp_path, "nav-convex", {0: -48.0, 1: -50.0}, folder)
    assert (folder / "nav_rbf_pearl.pt").read_bytes() == b"variant"
    publish_best_policy(tmp_path, "nav-convex", {0: -30.0, 1: -50.0}, folder)
    assert (folder / "nav_rbf_pearl.pt").read_bytes() == bytes([0])
    assert json.loads((folder / "checkpoints.json").read_text())["nav_rbf_pearl.pt"]["family"] == "nav-convex"


def test_every_navigation_variant_publishes_to_the_one_navigation_policy(tmp_path):
    from ari_twin.learning.experiments.families import published_policy
    from ari_twin.learning.experiments.meta_social import publish_best_policy

    names = {f: published_policy(f) for f in ("nav-convex", "nav-convex-robot-frame", "nav-convex-residual")}
    assert set(names.values()) == {"nav_rbf_pearl.pt"}
    assert (
        published_policy("gaze-mlp") == "gaze_mlp_rbf_pearl.pt"
        and published_policy("gaze-convex") == "gaze_rbf_pearl.pt"
    )
    runs = tmp_path / "nav-convex-residual" / "runs"
    runs.mkdir(parents=True)
    (runs / "policy_rbf_seed3.pt").write_bytes(b"residual")
    folder = tmp_path / "published"
    folder.mkdir()
    (folder / "checkpoints.json").write_text(
        json.dumps({"nav_rbf_pearl.pt": {"family": "nav-convex", "seed": 0, "mean_return": -48.0}})
    )
    assert publish_best_policy(tmp_path, "nav-convex-residual", {3: -27.0}, folder) == folder / "nav_rbf_pearl.pt"
    assert (folder / "nav_rbf_pearl.pt").read_bytes() == b"residual"
    assert json.loads((folder / "checkpoints.json").read_text())["nav_rbf_pearl.pt"]["family"] == "nav-convex-residual"


def test_a_residual_family_shares_its_plain_familys_references_and_takes_no_prior_data():
    import dataclasses

    from ari_twin.learning.experiments.families import reference_family
    from ari_twin.learning.experiments.headroom import HeadroomConfig
    from ari_twin.learning.experiments.meta_social import SocialMetaConfig

    assert reference_family("nav-convex-residual") == "nav-convex-robot-frame"
    assert reference_family("gaze-mlp") == "gaze-mlp"
    assert "nav-convex-residual" not in HeadroomConfig().families
    with pytest.raises(ValueError, match="share the references of"):
        HeadroomConfig(families=("nav-convex-residual",)).validate()
    residual = SocialMetaConfig(experiments=("nav-convex-residual",))
    residual.validate()
    with pytest.raises(ValueError, match="prior_worlds needs plain actions"):
        dataclasses.replace(residual, meta=dataclasses.replace(residual.meta, prior_worlds=1)).validate()


def test_scripted_references_of_a_residual_family_run_on_its_plain_env():
    run = {"env": "social-nav", "scripted": "best-fixed", "seed": 3, "episode_steps": 20}
    shared = score(PolicyRun(**run, family="nav-convex-residual"), 1)
    plain = score(PolicyRun(**run, family="nav-convex-robot-frame"), 1)
    assert shared["family"] == "nav-convex-robot-frame"
    assert [e["reward_components"] for e in shared["episodes"]] == [e["reward_components"] for e in plain["episodes"]]
