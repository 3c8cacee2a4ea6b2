"""`AriCrowdNav-v0`: the gymnasium contract, CrowdNav's rewards with the shaping, the robot-centric observation,
a trained policy written and read back, and the training entry point at a tiny budget (in a subprocess)."""

from __future__ import annotations

import ari_twin

# isort: split

import dataclasses
import json
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ari_twin.learning.envs  # noqa: F401  (registers the ids)
from ari_twin.base.checkpoint import CheckpointError
from ari_twin.learning.navigation.bench import BenchSetting, bench
from ari_twin.learning.navigation.crowd_env import (
    AriCrowdNavEnv,
    CrowdNavConfig,
    LearnedNavPolicy,
    observation,
)
from ari_twin.learning.navigation.crowd_rewards import COLLISION_REWARD, SUCCESS_REWARD, d65_components
from ari_twin.learning.navigation.episode import NavEpisode
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.learning.rl.sac import SAC, SACConfig
from ari_twin.sim.people.pedestrians import Pedestrians


def _scene(starts, goals) -> Scenario:
    people = Pedestrians(np.array(starts, float).reshape(-1, 2), np.array(goals, float).reshape(-1, 2))
    return Scenario(
        "test", np.array([0.0, -4.0, np.pi / 2]), np.array([0.0, 4.0]), people, (), 25.0, ((-7, -7), (7, 7))
    )


def _run_to_end(env: AriCrowdNavEnv, action) -> tuple[float, list[float], dict]:
    rewards, info, done = [], {}, False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.asarray(action, float))
        rewards.append(reward)
        done = terminated or truncated
    return float(np.sum(rewards)), rewards, info


def test_the_env_keeps_gymnasiums_contract_and_repeats_from_a_seed():
    env = gym.make("AriCrowdNav-v0").unwrapped
    check_env(env, skip_render_check=True)
    first, _ = env.reset(seed=3)
    again, _ = env.reset(seed=3)
    other, _ = env.reset(seed=4)
    assert first.shape == env.observation_space.shape == (7 + 5 * 5,) and first.dtype == np.float32
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


def test_crowdnav_reward_with_a_telescoping_shaping():
    env = AriCrowdNavEnv(CrowdNavConfig(humans=0, holonomic=True, discount=1.0, progress_weight=0.25))
    env.reset(seed=0)
    env.episode = _make_episode(env, _scene(np.zeros((0, 2)), np.zeros((0, 2))))
    total, rewards, info = _run_to_end(env, (1.0, 0.0))  # the frame's x points at the goal
    assert info["outcome"] == "success"
    travelled = 8.0 - info["metrics"]["path_length_m"]  # distance left at the end
    assert total == pytest.approx(SUCCESS_REWARD + 0.25 * (8.0 - travelled), abs=1e-6)
    assert rewards[-1] > SUCCESS_REWARD


def test_a_collision_costs_a_quarter_and_discomfort_costs_before_it():
    env = AriCrowdNavEnv(CrowdNavConfig(humans=1, holonomic=True, progress_weight=0.0))
    env.reset(seed=0)
    env.episode = _make_episode(env, _scene([[0.0, 0.0]], [[0.0, 0.0]]))
    _, rewards, info = _run_to_end(env, (1.0, 0.0))
    assert info["outcome"] == "collision_human"
    assert rewards[-1] == pytest.approx(COLLISION_REWARD)
    assert all(r <= 0.0 for r in rewards) and any(-0.25 < r < 0.0 for r in rewards[:-1])


def test_behind_the_shield_the_base_never_drives_into_a_person_in_its_way():
    for shield in (False, True):
        env = AriCrowdNavEnv(CrowdNavConfig(humans=1, progress_weight=0.0, shield=shield))
        env.reset(seed=0)
        env.episode = _make_episode(env, _scene([[0.0, 0.0]], [[0.0, 0.0]]))  # standing on the straight line
        replaced, info, done = [], {}, False
        while not done:
            _, _, terminated, truncated, info = env.step(np.array([0.0, 1.0]))  # full speed ahead
            replaced.append(info["shielded"])
            done = terminated or truncated
        if shield:
            assert info["outcome"] != "collision_human" and any(replaced)
            assert info["metrics"]["min_distance_m"] > 0.0
        else:
            assert info["outcome"] == "collision_human" and not any(replaced)


def test_d65_reward_is_eq_5_36_and_pays_the_final_state_for_the_steps_left():
    weights = (0.4, 0.3, 0.1, 0.1, 0.1)
    config = CrowdNavConfig(humans=0, holonomic=True, progress_weight=0.0, reward="d65", d65_weights=weights)
    env = AriCrowdNavEnv(config)
    env.reset(seed=0)
    env.episode = _make_episode(env, _scene(np.zeros((0, 2)), np.zeros((0, 2))))
    _, reward, *_ = env.step(np.array([1.0, 0.0]))  # 0.25 m toward the goal 8 m away, nobody around
    r_g = 1.0 - 7.75 / 8.0
    assert reward == pytest.approx(0.4 * r_g + 0.1 * 1.0 + 0.1 * 1.0)  # R_s = R_a = 1, R_c = R_v = 0 alone
    _, rewards, info = _run_to_end(env, (1.0, 0.0))
    assert info["outcome"] == "success"
    steps_left = round((25.0 - env.episode.time_s) / 0.25)
    components = d65_components(env.episode, corrected=False)
    assert rewards[-1] == pytest.approx(float(np.dot(weights, components)) * (1 + steps_left))

    env = AriCrowdNavEnv(dataclasses.replace(config, humans=1))
    env.reset(seed=0)
    env.episode = _make_episode(env, _scene([[0.0, 0.0]], [[0.0, 0.0]]))
    _, rewards, info = _run_to_end(env, (1.0, 0.0))
    assert info["outcome"] == "collision_human"
    steps_left = round((25.0 - env.episode.time_s) / 0.25)
    components = d65_components(env.episode, corrected=False)
    assert components[1] == -1.0  # R_c: in contact
    assert rewards[-1] == pytest.approx(float(np.dot(weights, components)) * (1 + steps_left))
    assert rewards[-1] < 0.0
    with pytest.raises(ValueError, match="d65_weights: 5 weights >= 0 summing to 1"):
        AriCrowdNavEnv(dataclasses.replace(config, d65_weights=(0.5, 0.5)))


def _make_episode(env: AriCrowdNavEnv, scenario: Scenario) -> NavEpisode:
    return NavEpisode(scenario, env.robot, visible=False)


def test_the_observation_is_robot_centric():
    robot = AriBase()
    episode = NavEpisode(_scene([[0.0, -2.0], [3.0, -4.0]], [[0.0, -2.0], [3.0, -4.0]]), robot, visible=False)
    obs = observation(episode.state(), robot, humans=3)
    assert obs[0] == pytest.approx(8.0)  # distance to the goal
    np.testing.assert_allclose(obs[1:3], [1.0, 0.0], atol=1e-9)  # the goal straight ahead
    person = obs[7:12]  # the nearest: 2 m ahead of base_footprint, 2.22 m ahead of the disc centre
    np.testing.assert_allclose(person[:2], [2.22, 0.0], atol=1e-6)
    assert person[4] == pytest.approx(2.22 - robot.radius_m - 0.3)
    np.testing.assert_allclose(obs[12:14], [0.22, -3.0], atol=1e-6)  # the second, on ARI's right
    assert obs[17] == 10.0 and obs[21] == 10.0  # the missing third, far away


def test_the_holonomic_frame_points_at_the_goal():
    robot = HolonomicRobot()
    scene = _scene(np.zeros((0, 2)), np.zeros((0, 2)))
    scene = dataclasses.replace(scene, robot_start=np.array([-4.0, 0.0, 0.3]), robot_goal=np.array([0.0, 4.0]))
    obs = observation(NavEpisode(scene, robot, visible=False).state(), robot, humans=0)
    np.testing.assert_allclose(obs[:3], [np.hypot(4, 4), 1.0, 0.0], atol=1e-9)


def test_a_trained_policy_is_written_small_and_read_back(tmp_path):
    config = CrowdNavConfig(humans=2)
    agent = SAC(7 + 5 * 2, 2, SACConfig(hidden=(16, 16)), seed=1)
    path = agent.save_policy(tmp_path / "p.pt", {"env": dataclasses.asdict(config)})
    policy = LearnedNavPolicy.load(path)
    assert policy.config == config
    obs = np.linspace(-1, 1, 17).astype(np.float32)
    np.testing.assert_allclose(policy.agent.act(obs, deterministic=True), agent.act(obs, deterministic=True))
    result = bench("sac", policy, BenchSetting(humans=2, episodes=2))
    assert result["episodes"] == 2
    wrong = SAC(5, 2, SACConfig(hidden=(16, 16))).save_policy(tmp_path / "w.pt", {"env": dataclasses.asdict(config)})
    with pytest.raises(CheckpointError, match="takes 5 observations, its env gives 17"):
        LearnedNavPolicy.load(wrong)
    with pytest.raises(CheckpointError, match="not a SAC policy"):
        SAC.from_policy(_full_checkpoint(tmp_path))


def _full_checkpoint(tmp_path):
    return SAC(3, 1, SACConfig(hidden=(8,))).save(tmp_path / "full.pt")


def test_training_entry_point_at_a_tiny_budget(tmp_path):
    out = tmp_path / "crowdnav"
    flags = ["--steps", "120", "--random-steps", "60", "--eval-every", "60", "--validation-episodes", "2"]
    flags += ["--test-episodes", "2", "--physics-test-episodes", "1", "--env.humans", "2", "--sac.batch-size", "16"]
    command = [sys.executable, "-m", "ari_twin.learning.experiments.crowdnav_sac", "--out", str(out), *flags]
    subprocess.run(command, check=True, capture_output=True, text=True, timeout=600)
    results = json.loads((out / "results.json").read_text())
    assert [p["step"] for p in results["curve"]] == [60, 120]
    assert set(results["test"]) == {"fast", "physics", "fast_to_physics_gap"}
    assert (out / "policy_best.pt").exists() and (out / "runs" / "state.json").exists()
    subprocess.run([*command, "--steps", "180"], check=True, capture_output=True, text=True, timeout=600)  # resumes
    assert [p["step"] for p in json.loads((out / "results.json").read_text())["curve"]] == [60, 120, 180]
    warm = [*command[:4], str(tmp_path / "warm"), *flags, "--steps", "240", "--sac.discount", "0.9"]
    subprocess.run([*warm, "--warm-start", str(out)], check=True, capture_output=True, text=True, timeout=600)
    state = json.loads((tmp_path / "warm" / "runs" / "state.json").read_text())
    assert state["warm_start"] == {"from": str(out), "step": 180}
    assert [p["step"] for p in state["curve"]] == [60, 120, 180, 240]
    refused = subprocess.run([*warm, "--warm-start", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2 and "runs/state.json not found" in refused.stderr


def test_the_learned_policy_is_paired_with_the_peers_runs_only(tmp_path):
    from ari_twin.learning.experiments.crowdnav_sac import paired_with_peers
    from ari_twin.learning.experiments.social_nav_bench import setting_key

    setting = BenchSetting(episodes=4)
    ours = {"policy": "sac+shield", "setting": dataclasses.asdict(setting)}
    ours["per_episode"] = [{"outcome": o} for o in ("success", "success", "success", "timeout")]
    for policy, outcomes in (("orca", ("collision_human",) * 4), ("sac", ("success",) * 4)):
        run = {"policy": policy, "per_episode": [{"outcome": o} for o in outcomes]}
        (tmp_path / f"{policy}__{setting_key(setting)}.json").write_text(json.dumps(run))
    tests = paired_with_peers(ours, tmp_path)
    assert list(tests) == ["sac+shield vs orca"]  # the learned policy's own run there is no peer
    assert tests["sac+shield vs orca"]["only_a"] == 3 and tests["sac+shield vs orca"]["only_b"] == 0
