"""SAC: the squashed Gaussian's log-density, learning signals, determinism, checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ari_twin.learning.rl.replay import random_transitions
from ari_twin.learning.rl.sac import SAC, CheckpointError, SACConfig, SquashedGaussianActor

SMALL = SACConfig(hidden=(32, 32), batch_size=16)


def _batch(rng: np.random.Generator, n: int = 16) -> dict[str, np.ndarray]:
    return random_transitions(rng, 3, 1, n)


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


def test_updates_fit_the_critic_on_a_fixed_batch():
    agent = SAC(3, 1, SMALL, seed=0)
    batch = _batch(np.random.default_rng(0))
    first = agent.update(batch)["critic_loss"]
    for _ in range(200):
        last = agent.update(batch)
    assert last["critic_loss"] < 0.5 * first


@pytest.mark.parametrize(("target_entropy", "direction"), [(5.0, +1), (-20.0, -1)])
def test_temperature_moves_toward_the_target_entropy(target_entropy, direction):
    # a tanh-squashed action in [-1, 1] has entropy <= log 2: a target of +5 is never met (alpha must grow),
    # one of -20 is always exceeded (alpha must shrink)
    config = SACConfig(hidden=(32, 32), batch_size=16, target_entropy=target_entropy)
    agent = SAC(3, 1, config, seed=0)
    rng = np.random.default_rng(0)
    alphas = [agent.update(_batch(rng))["alpha"] for _ in range(50)]
    assert np.all(direction * np.diff([config.initial_alpha, *alphas]) > 0)


def test_a_fixed_temperature_takes_no_steps():
    config = SACConfig(hidden=(32, 32), batch_size=16, fixed_alpha=0.3)
    agent = SAC(3, 1, config, seed=0)
    rng = np.random.default_rng(0)
    alphas = [agent.update(_batch(rng))["alpha"] for _ in range(20)]
    assert alphas == pytest.approx([0.3] * 20, rel=1e-6)


def test_the_global_torch_rng_is_neither_read_nor_changed():
    def run() -> np.ndarray:
        agent = SAC(3, 1, SMALL, seed=4)
        rng = np.random.default_rng(0)
        for _ in range(3):
            agent.update(_batch(rng))
        return agent.act(np.ones(3))  # stochastic: draws policy noise

    torch.manual_seed(0)
    state = torch.get_rng_state()
    first = run()
    assert torch.equal(torch.get_rng_state(), state)
    torch.manual_seed(123)  # another global state: the same run
    np.testing.assert_array_equal(run(), first)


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
    for b in batches:
        straight.update(b)
    resumed = SAC(3, 1, SMALL, seed=3)
    for b in batches[:3]:
        resumed.update(b)
    fresh = SAC(3, 1, SMALL, seed=99)
    fresh.load(resumed.save(tmp_path / "sac.pt"))
    for b in batches[3:]:
        fresh.update(b)
    obs = np.ones(3, np.float32)
    np.testing.assert_array_equal(fresh.act(obs, deterministic=True), straight.act(obs, deterministic=True))
    np.testing.assert_array_equal(fresh.act(obs), straight.act(obs))  # the noise stream continues too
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
    with pytest.raises(ValueError, match="fixed_alpha"):
        SACConfig(fixed_alpha=0.0).validate()
    with pytest.raises(ValueError, match="fixed_alpha"):
        SACConfig(fixed_alpha=1.0, target_entropy=-1.0).validate()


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
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(tmp_path / "tensorboard" / "ours_seed0")).Reload()
    logged = set(events.Tags()["scalars"])
    expected = {"evaluation/return", "train/critic_loss", "train/actor_loss", "train/alpha", "train/env_steps_per_s"}
    assert expected <= logged
