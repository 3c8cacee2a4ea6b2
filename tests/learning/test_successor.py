"""QL, SF-QL and SFR-QL: encodings, reward models, GPI, and a learning smoke test."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from ari_twin.base.checkpoint import CheckpointError
from ari_twin.learning.envs.racer import RacerTask
from ari_twin.learning.experiments.racer_transfer import RacerTransferConfig, task_sequence
from ari_twin.learning.rl.networks import PerActionMLP
from ari_twin.learning.rl.replay import ReplayBuffer
from ari_twin.learning.rl.successor import SFQLAgent, SFRQLAgent, TransferConfig, bin_encoding, make_agent

TASK = RacerTask(((0.3,), (0.5, 0.9), (0.1,)), ((0.1,), (0.05, 0.2), (0.1,)))


def test_bin_encoding_interpolates_linearly_between_centres():
    u = bin_encoding(np.array([0.0, 0.25, 1.0]), 11)
    assert u.shape == (3, 11)
    np.testing.assert_allclose(u[0], np.eye(11)[0], atol=1e-12)
    np.testing.assert_allclose(u[1, 2:4], [0.5, 0.5])
    np.testing.assert_allclose(u.sum(axis=1), 1.0)
    np.testing.assert_allclose(u[2], np.eye(11)[10], atol=1e-12)


def test_sfr_q_is_the_reward_weighted_sum_of_xi():
    agent = SFRQLAgent(120, 3, 3, TransferConfig(), seed=0)
    agent.start_task(TASK)
    states = torch.rand(4, 120, generator=torch.Generator().manual_seed(0))
    xi = agent.networks[0](states)  # (B, A, 3 * 11)
    centres = np.linspace(0, 1, 11)
    r = TASK.component_rewards(np.repeat(centres[:, None], 3, axis=1)).T.reshape(-1)
    q = agent.q_values(states, agent.networks[0]).detach()
    np.testing.assert_allclose(q, xi.detach().numpy() @ r, rtol=1e-5, atol=1e-6)  # float32 sums near 0


def test_sf_weights_are_the_least_squares_fit():
    agent = SFQLAgent(120, 3, 3, TransferConfig(), seed=0)
    agent.start_task(TASK)
    phi = np.random.default_rng(5).uniform(0, 1, (3000, 3))
    fitted, *_ = np.linalg.lstsq(phi, TASK.reward(phi), rcond=None)
    np.testing.assert_allclose(agent.weights.numpy(), fitted, atol=0.05)


def test_gpi_takes_the_best_policy_per_action():
    agent = SFRQLAgent(120, 3, 3, TransferConfig(), seed=1)
    agent.start_task(TASK)
    agent.start_task(TASK)  # a second network, copied from the first
    with torch.no_grad():
        for p in agent.networks[1].parameters():
            p.add_(0.5)
    states = torch.rand(5, 120, generator=torch.Generator().manual_seed(0))
    expected = torch.maximum(agent.q_values(states, agent.networks[0]), agent.q_values(states, agent.networks[1]))
    torch.testing.assert_close(agent.greedy_q(states), expected)
    agent.config = dataclasses.replace(agent.config, gpi=False)  # the ablation acts with the current network
    torch.testing.assert_close(agent.greedy_q(states), agent.q_values(states, agent.networks[1]))
    assert len(agent.networks) == 2  # the earlier network is kept all the same


def test_per_action_mlp_matches_separate_networks():
    net = PerActionMLP(4, (3,), 2, actions=3, generator=torch.Generator().manual_seed(0))
    x = torch.rand(6, 4)
    out = net(x)
    for a in range(3):
        h = torch.relu(x @ net.weights[0][a] + net.biases[0][a])
        torch.testing.assert_close(out[:, a], h @ net.weights[1][a] + net.biases[1][a])


def test_replay_buffer_wraps_and_samples_reproducibly():
    buffer = ReplayBuffer(3, {"x": (1,)})
    for k in range(5):
        buffer.add(x=[k])
    assert buffer.size == 3 and sorted(buffer.arrays["x"][:, 0]) == [2, 3, 4]
    a = buffer.sample(4, np.random.default_rng(0))["x"]
    b = buffer.sample(4, np.random.default_rng(0))["x"]
    np.testing.assert_array_equal(a, b)
    with pytest.raises(KeyError, match="lacks"):
        buffer.add(y=1)


def test_bad_configurations_fail_before_training():
    with pytest.raises(ValueError, match="unknown algorithm"):
        make_agent("DQN", 120, 3, 3, TransferConfig(), 0)
    with pytest.raises(ValueError, match="unknown algorithm"):
        RacerTransferConfig(agents=("SAC",)).validate()
    with pytest.raises(ValueError, match="bins"):
        TransferConfig(bins=1).validate()
    with pytest.raises(ValueError, match="updates_per_step"):
        TransferConfig(updates_per_step=0).validate()
    with pytest.raises(ValueError, match="multiple of 200"):
        RacerTransferConfig(steps_per_task=250).validate()


def test_transfer_measures_from_known_returns():
    from ari_twin.learning.experiments.racer_transfer import FINAL_EPISODES, transfer_measures

    episodes = FINAL_EPISODES + 2  # (runs 2, tasks 3, episodes 12): episode e of task k returns 100 k + e
    returns = (
        100.0 * np.arange(3)[None, :, None] + np.arange(episodes)[None, None, :] + np.array([0.0, 1.0])[:, None, None]
    )
    measures = transfer_measures(returns)
    np.testing.assert_allclose(measures["jumpstart"], [150.0, 151.0])  # first episodes of tasks 2 and 3: 100, 200
    np.testing.assert_allclose(measures["final_return"], [100.0 + 6.5, 101.0 + 6.5])  # episodes 2..11: mean 6.5
    np.testing.assert_allclose(measures["mean_return"], [105.5, 106.5])


def test_best_fixed_action_and_best_action_per_task_from_known_returns():
    from ari_twin.learning.experiments.racer_transfer import best_fixed_action, reference_returns

    config = RacerTransferConfig(tasks=2, steps_per_task=400, runs=2)  # 2 episodes per task
    returns = {  # (runs, tasks * episodes): straight is best on task 0, left on task 1
        "straight": np.array([[10.0, 10.0, 0.0, 0.0], [8.0, 8.0, 2.0, 2.0]]),
        "left": np.array([[4.0, 4.0, 6.0, 6.0], [0.0, 0.0, 4.0, 4.0]]),
        "random": np.array([[1.0, 1.0, 1.0, 1.0], [3.0, 3.0, 3.0, 3.0]]),
        "QL": np.zeros((2, 4)),
    }
    assert best_fixed_action(returns) == "straight"  # mean 5 against left's 3.5
    references = reference_returns(config, returns)
    np.testing.assert_allclose(references["random"], [1.0, 3.0])
    np.testing.assert_allclose(references["best fixed action"], [5.0, 5.0])
    np.testing.assert_allclose(references["best action per task"], [8.0, 6.0])  # (10 + 6) / 2, (8 + 4) / 2
    assert list(references) == ["random", "best fixed action", "best action per task"]  # no oracle ran
    assert best_fixed_action({"QL": np.zeros((2, 4))}) is None


def test_task_sequences_depend_on_seed_and_run_only():
    config = RacerTransferConfig(tasks=3)
    assert task_sequence(config, 1) == task_sequence(config, 1)
    assert task_sequence(config, 1) != task_sequence(config, 2)


def test_experiment_smoke_in_a_subprocess(tmp_path):
    command = [
        sys.executable,
        "-m",
        "ari_twin.learning.experiments.racer_transfer",
        "--tasks",
        "2",
        "--steps-per-task",
        "200",
        "--runs",
        "2",
        "--workers",
        "1",
        "--out",
        str(tmp_path / "racer"),
    ]
    subprocess.run(command, check=True, capture_output=True, timeout=300)
    summary = json.loads((tmp_path / "racer" / "summary.json").read_text())
    assert set(summary["agents"]) == {"QL", "SF-QL", "SFR-QL", "random", "straight", "left", "right", "oracle"}
    references = ("random", "oracle", "best fixed action", "best action per task")
    assert set(summary["tests_against_references"]) == {
        f"{a} vs {r}" for a in ("QL", "SF-QL", "SFR-QL") for r in references
    }
    assert summary["agents"]["random"]["normalised_score"] == pytest.approx(0.0, abs=1e-12)
    assert summary["agents"]["oracle"]["normalised_score"] == pytest.approx(1.0)
    assert set(summary["transfer_tests"]) == {"jumpstart", "final_return"}
    assert set(summary["transfer_tests"]["jumpstart"]) == {"QL vs SF-QL", "QL vs SFR-QL", "SF-QL vs SFR-QL"}
    assert (tmp_path / "racer" / "returns.png").stat().st_size > 0
    verdicts = json.loads((tmp_path / "racer" / "verdicts.json").read_text())  # inside --out unless told
    assert [v["claim"] for v in verdicts] == ["racer: SFR-QL > QL", "racer: QL > SF-QL", "racer: SFR-QL > SF-QL"]
    config = json.loads((tmp_path / "racer" / "config.json").read_text())
    assert config["tasks"] == 2
    events = (tmp_path / "racer" / "tensorboard").glob("*_run*/events.out.tfevents.*")
    assert len(list(events)) == 16  # (3 agents + 5 references) x 2 runs


def test_results_do_not_depend_on_where_jobs_run(tmp_path):
    from ari_twin.learning.experiments.racer_transfer import run_experiment

    base = RacerTransferConfig(agents=("QL", "SFR-QL"), tasks=1, steps_per_task=200, runs=2, workers=1)
    serial = run_experiment(base, tmp_path / "serial")
    parallel = run_experiment(dataclasses.replace(base, workers=2), tmp_path / "parallel")
    assert serial["agents"] == parallel["agents"]
    pytest.importorskip("ray")
    on_ray = run_experiment(dataclasses.replace(base, ray_address="local"), tmp_path / "ray")
    assert serial["agents"] == on_ray["agents"]


def test_a_rerun_resumes_from_the_finished_jobs_and_refuses_another_config(tmp_path):
    from ari_twin.base.errors import ConfigError
    from ari_twin.learning.experiments.racer_transfer import run_experiment

    out = tmp_path / "racer"
    base = RacerTransferConfig(agents=("QL",), tasks=1, steps_per_task=200, runs=2, workers=1)
    run_experiment(base, out)
    first = json.loads((out / "returns.json").read_text())["QL"]
    done = json.loads((out / "runs" / "QL_run1.json").read_text())
    assert len(first) == 2 and len(done) == 1  # two runs of one 200-step episode
    (out / "runs" / "QL_run1.json").write_text(json.dumps([done[0] + 1000.0]))  # a finished job is not rerun
    (out / "runs" / "QL_run0.json").unlink()  # a missing one is, with the same result
    run_experiment(dataclasses.replace(base, workers=2), out)
    assert json.loads((out / "returns.json").read_text())["QL"] == [first[0], [round(done[0] + 1000.0, 3)]]
    run_experiment(dataclasses.replace(base, runs=3), out)  # more runs: the finished ones are kept
    assert json.loads((out / "returns.json").read_text())["QL"][1] == [round(done[0] + 1000.0, 3)]
    with pytest.raises(ConfigError, match=r"racer: its finished jobs were made with other tasks"):
        run_experiment(dataclasses.replace(base, tasks=2), out)
    run_experiment(base, out, restart=True)
    assert json.loads((out / "runs" / "QL_run1.json").read_text()) == done
    saved = json.loads((out / "config.json").read_text())
    del saved["agent"]["gpi"], saved["references"]  # a folder made before these fields existed: their defaults
    (out / "config.json").write_text(json.dumps(saved))
    run_experiment(base, out)
    with pytest.raises(ConfigError, match="other agent"):
        run_experiment(dataclasses.replace(base, agent=TransferConfig(gpi=False)), out)


def test_configs_round_trip_through_json_and_reject_unknown_fields(tmp_path):
    from ari_twin.learning.experiments.configs import from_dict, load_config

    config = RacerTransferConfig(tasks=3, agents=("QL",), agent=TransferConfig(hidden=(10, 10)))
    path = tmp_path / "config.json"
    path.write_text(json.dumps(dataclasses.asdict(config)))
    assert load_config(RacerTransferConfig, path) == config
    with pytest.raises(ValueError, match=r"config.agent: unknown field\(s\) \['hiden'\]"):
        from_dict(RacerTransferConfig, {"agent": {"hiden": [3]}})


@pytest.mark.parametrize("algorithm", ["QL", "SFR-QL"])
def test_checkpoint_resume_gives_the_uninterrupted_result(tmp_path, algorithm):
    rng = np.random.default_rng(3)
    transitions = [
        (
            rng.random(120).astype(np.float32),
            int(rng.integers(3)),
            float(rng.random()),
            rng.random(120).astype(np.float32),
            rng.random(3),
        )
        for _ in range(260)
    ]

    def run(agent, items):
        for state, action, reward, next_state, phi in items:
            agent.act(state)
            agent.observe(state, action, reward, next_state, phi)

    straight = make_agent(algorithm, 120, 3, 3, TransferConfig(), seed=4)
    straight.start_task(TASK)
    run(straight, transitions)
    first = make_agent(algorithm, 120, 3, 3, TransferConfig(), seed=4)
    first.start_task(TASK)
    run(first, transitions[:150])
    path = first.save(tmp_path / "agent.pt")
    resumed = make_agent(algorithm, 120, 3, 3, TransferConfig(), seed=99)
    other_task = RacerTask(((0.5,), (0.5,), (0.5,)), ((0.1,), (0.1,), (0.1,)))
    with pytest.raises(CheckpointError, match="saved on task"):
        make_agent(algorithm, 120, 3, 3, TransferConfig(), seed=99).load(path, other_task)
    resumed = make_agent(algorithm, 120, 3, 3, TransferConfig(), seed=99)
    resumed.load(path, TASK)
    run(resumed, transitions[150:])
    for a, b in zip(straight.networks[-1].parameters(), resumed.networks[-1].parameters()):
        torch.testing.assert_close(a, b)


def test_a_new_task_samples_only_its_own_transitions():
    # the replay buffer used to keep its write pointer across tasks, so a new task's first samples were
    # the previous task's transitions (issue 12)
    agent = make_agent("QL", 120, 3, 3, TransferConfig(buffer_size=500, warmup_steps=10**6), seed=0)
    rng = np.random.default_rng(0)
    agent.start_task(RacerTask.sample(rng))
    for _ in range(300):
        agent.observe(np.zeros(120, np.float32), 0, -1.0, np.zeros(120, np.float32), np.zeros(3))
    agent.start_task(RacerTask.sample(rng))
    for _ in range(50):
        agent.observe(np.ones(120, np.float32), 1, 1.0, np.ones(120, np.float32), np.ones(3))
    batch = agent.buffer.sample(1000, np.random.default_rng(1))
    assert np.all(batch["r"] == 1.0) and np.all(batch["a"] == 1)


@pytest.mark.parametrize("updates", [1, 3])
def test_each_step_takes_the_configured_number_of_updates(updates):
    agent = make_agent("SFR-QL", 120, 3, 3, TransferConfig(warmup_steps=5, updates_per_step=updates), seed=0)
    agent.start_task(TASK)
    rng = np.random.default_rng(0)
    losses = [
        agent.observe(rng.random(120).astype(np.float32), 0, 0.5, rng.random(120).astype(np.float32), rng.random(3))
        for _ in range(8)
    ]
    assert losses[:4] == [None] * 4 and all(isinstance(loss, float) for loss in losses[4:])
    adam_steps = {int(s["step"]) for s in agent.optimizer.state_dict()["state"].values()}
    assert adam_steps == {4 * updates}  # 4 steps past the warm-up, `updates` gradient steps each


@pytest.mark.parametrize("algorithm", ["SF-QL", "SFR-QL"])
def test_a_new_task_network_is_a_copy_or_fresh_as_configured(algorithm):
    def networks_after_two_tasks(new_network):
        agent = make_agent(algorithm, 120, 3, 3, TransferConfig(new_network=new_network), seed=0)
        agent.start_task(TASK)
        agent.start_task(TASK)
        return [torch.cat([p.flatten() for p in n.parameters()]) for n in agent.networks]

    first, second = networks_after_two_tasks("copy")
    torch.testing.assert_close(first, second)
    first_fresh, second_fresh = networks_after_two_tasks("fresh")
    torch.testing.assert_close(first_fresh, first)  # the first task's network does not depend on the choice
    assert not torch.allclose(second_fresh, first)  # new initial weights for the second task
    with pytest.raises(ValueError, match="new_network"):
        TransferConfig(new_network="zero").validate()  # type: ignore[arg-type]
