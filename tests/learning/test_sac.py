"""SAC: the squashed Gaussian's log-density, learning signals, determinism, checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ari_twin.learning.rl.sac import SAC, CheckpointError, SACConfig, SquashedGaussianActor

SMALL = SACConfig(hidden=(32, 32), batch_size=16)


def _batch(rng: np.random.Generator, n: int = 16) -> dict[str, np.ndarray]:
    return {
        "obs": rng.normal(size=(n, 3)).astype(np.float32),
        "action": rng.uniform(-1, 1, (n, 1)).astype(np.float32),
        "reward": rng.normal(size=n).astype(np.float32),
        "next_obs": rng.normal(size=(n, 3)).astype(np.float32),
        "done": np.zeros(n, np.float32),
    }


def test_squashed_log_prob_is_a_density_on_minus_one_to_one():
    torch.manual_seed(0)
    actor = SquashedGaussianActor(2, 1, (8,))
    obs = torch.zeros(1, 2)
    with torch.no_grad():
        mean, log_std = actor.head(torch.relu(actor.body(obs))).chunk(2, dim=-1)
        a = torch.linspace(-0.999, 0.999, 20001)[:, None]
        u = torch.atanh(a)
        density = torch.distributions.Normal(mean, log_std.exp()).log_prob(u).exp()[:, 0] / (1 - a[:, 0] ** 2)
        # the actor's log-probability of a sample agrees with the change-of-variables density
        action, log_prob = actor(obs.repeat(200, 1))
        expected = torch.distributions.Normal(mean, log_std.exp()).log_prob(torch.atanh(action)).sum(-1) - torch.log(
            1 - action[:, 0] ** 2
        )
    assert torch.trapezoid(density, a[:, 0]) == pytest.approx(1.0, abs=1e-2)
    torch.testing.assert_close(log_prob, expected, atol=1e-3, rtol=1e-3)
    assert torch.all(action.abs() <= 1)


def test_updates_fit_the_critic_and_tune_the_temperature():
    agent = SAC(3, 1, SMALL, seed=0)
    batch = _batch(np.random.default_rng(0))
    first = agent.update(batch)["critic_loss"]
    for _ in range(200):
        last = agent.update(batch)
    assert last["critic_loss"] < first
    assert last["alpha"] != pytest.approx(SMALL.initial_alpha)


def test_same_seed_same_learning():
    runs = []
    for _ in range(2):
        agent = SAC(3, 1, SMALL, seed=7)
        rng = np.random.default_rng(1)
        for _ in range(5):
            agent.update(_batch(rng))
        runs.append(agent.act(np.ones(3), deterministic=True))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_checkpoint_resume_continues_exactly(tmp_path):
    rng = np.random.default_rng(2)
    batches = [_batch(rng) for _ in range(6)]
    straight = SAC(3, 1, SMALL, seed=3)
    torch.manual_seed(11)
    for b in batches:
        straight.update(b)
    resumed = SAC(3, 1, SMALL, seed=3)
    torch.manual_seed(11)
    for b in batches[:3]:
        resumed.update(b)
    path = resumed.save(tmp_path / "sac.pt")
    rng_state = torch.get_rng_state()
    fresh = SAC(3, 1, SMALL, seed=99)
    fresh.load(path)
    torch.set_rng_state(rng_state)
    for b in batches[3:]:
        fresh.update(b)
    obs = np.ones(3, np.float32)
    np.testing.assert_allclose(fresh.act(obs, deterministic=True), straight.act(obs, deterministic=True), atol=1e-6)
    assert fresh.updates == straight.updates == 6


def test_bad_checkpoints_are_clear_errors(tmp_path):
    agent = SAC(3, 1, SMALL, seed=0)
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="cannot read"):
        agent.load(corrupt)
    other = SAC(4, 2, SMALL, seed=0).save(tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="this agent is"):
        agent.load(other)
    with pytest.raises(ValueError, match="polyak"):
        SACConfig(polyak=0.0).validate()


def test_pendulum_experiment_smoke_in_a_subprocess(tmp_path):
    import json
    import subprocess
    import sys

    command = [
        sys.executable,
        "-m",
        "ari_twin.learning.experiments.sac_pendulum",
        "--steps",
        "1050",
        "--seeds",
        "0",
        "--out",
        str(tmp_path),
    ]
    subprocess.run(command, check=True, capture_output=True, timeout=300)
    results = json.loads((tmp_path / "results.json").read_text())
    assert len(results["summary"]["ours"]["final_returns"]) == 1
    assert (tmp_path / "curves.png").exists() and (tmp_path / "config.json").exists()
