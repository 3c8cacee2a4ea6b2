"""AriGaze-v0 and AriSocialNav-v0: the gymnasium contract in both fidelities, and what the fidelities share."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ari_twin.learning.envs  # noqa: F401  (registers the ids)
from ari_twin.base.errors import ConfigError
from ari_twin.controllers.diff_drive import Twist
from ari_twin.learning.envs import make_ari_env
from ari_twin.learning.envs.gaze import AriGazeEnv, split_observation
from ari_twin.learning.envs.reward_families import ConvexTask
from ari_twin.learning.envs.social_nav import AriSocialNavEnv, action_to_twist
from ari_twin.learning.envs.twin import KinematicTwin, PhysicsTwin, make_twin
from ari_twin.models.ari_v1 import BASE_ANGULAR_VELOCITY_MAX_RAD_S
from ari_twin.sim.ground_truth import PeopleIndex

ENVS = ("AriGaze-v0", "AriSocialNav-v0")


@pytest.mark.parametrize("env_id", ENVS)
def test_contract_check_env_spaces_and_components(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    components = env.unwrapped.components
    steps, truncated = 0, False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(reward) and not terminated
        assert tuple(info["reward_components"]) == components
        assert reward == pytest.approx(env.unwrapped.task(np.array(list(info["reward_components"].values()))))
        steps += 1
    assert steps == 200


@pytest.mark.parametrize("env_id", ENVS)
def test_same_seed_same_trajectory_reset_randomises_no_shared_memory(env_id):
    def rollout(seed: int) -> np.ndarray:
        env = gym.make(env_id)
        env.action_space.seed(seed)
        observations = [env.reset(seed=seed)[0]]
        for _ in range(20):
            observations.append(env.step(env.action_space.sample())[0])
        return np.array(observations)

    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert not np.allclose(rollout(3)[0], rollout(4)[0])
    env = gym.make(env_id)
    first, _ = env.reset(seed=0)
    second, *_ = env.step(env.action_space.sample())
    assert not np.shares_memory(first, second)


def test_gaze_observation_layout_and_head_moves_the_field_of_view():
    env = AriGazeEnv(task=ConvexTask((1.0, 0.0, 0.0)))
    obs, _ = env.reset(seed=1)
    heatmaps, sound, head = split_observation(obs)
    assert heatmaps.shape == (18, 7, 7) and sound.shape == (14, 8) and head.shape == (2,)
    for _ in range(3):
        obs, *_ = env.step(np.array([1.0, 0.0]))
    # three full pan steps: 3 x 18.4 deg within the joint's velocity limit (kinematic mode).
    assert split_observation(obs)[2][0] == pytest.approx(3 * env.scene.max_step_rad[0] * 0.9, abs=1e-6)
    for _ in range(20):
        obs, *_ = env.step(np.array([1.0, 1.0]))
    pan, tilt = split_observation(obs)[2]
    assert pan == pytest.approx(1.309 - 0.07, abs=1e-3) and tilt == pytest.approx(0.436 - 0.07, abs=1e-3)


def test_bad_actions_and_fidelities_fail_clearly():
    env = AriGazeEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="pan, tilt"):
        env.step(np.array([np.nan, 0.0]))
    nav = AriSocialNavEnv()
    with pytest.raises(RuntimeError, match="reset"):
        nav.step(np.zeros(2))
    with pytest.raises(ConfigError, match="unknown fidelity 'gpu'"):
        make_twin("gpu", nav.config.world(), 0.2)
    with pytest.raises(ValueError, match="unknown environment"):
        make_ari_env("kitchen")


def test_navigation_actions_map_onto_the_base_limits():
    assert action_to_twist(np.array([1.0, 1.0])) == (1.0, pytest.approx(BASE_ANGULAR_VELOCITY_MAX_RAD_S))
    assert action_to_twist(np.array([-0.5, -1.0])) == (-0.2, pytest.approx(-0.5 * BASE_ANGULAR_VELOCITY_MAX_RAD_S))
    env = AriSocialNavEnv()
    env.reset(seed=0, options={"goal": (1.0, 5.0)})
    for _ in range(30):  # 6 s straight ahead at full speed: 1 m/s after 1 s of acceleration
        env.step(np.array([0.0, 1.0]))
    assert env.twin.robot_pose()[0] == pytest.approx(14.0 - (6.0 - 0.5), abs=0.05)


def test_landmarks_of_the_fast_twin_are_the_world_sites():
    env = AriGazeEnv(fidelity="physics")
    env.reset(seed=2)
    env.step(np.array([0.5, 0.2]))
    twin = env.twin
    assert isinstance(twin, PhysicsTwin)
    world = twin.world
    mujoco.mj_forward(world.model, world.data)
    sites = world.data.site_xpos[PeopleIndex.build(world.model, len(world.looks)).landmark_sites]
    np.testing.assert_allclose(twin.landmarks(), sites, atol=1e-9)


def test_fast_and_physics_twins_agree_on_the_head_camera_and_follow_the_same_commands():
    gaze = AriGazeEnv().config
    fast, physics = (make_twin(f, gaze.world(), 0.2) for f in ("fast", "physics"))
    assert isinstance(fast, KinematicTwin)
    for twin in (fast, physics):
        twin.reset(5)
    position_fast, rotation_fast = fast.head_camera()
    position_physics, rotation_physics = physics.head_camera()
    np.testing.assert_allclose(position_fast, position_physics, atol=0.01)  # the physical base settles on its wheels
    np.testing.assert_allclose(rotation_fast, rotation_physics, atol=0.01)
    np.testing.assert_array_equal(fast.crowd.position, physics.crowd.position)
    for _ in range(10):
        for twin in (fast, physics):
            twin.step(np.array([0.8, -0.3]), Twist(0.0, 0.0))
    np.testing.assert_allclose(fast.head_angles(), physics.head_angles(), atol=0.08)  # ruckig's acceleration limit
    np.testing.assert_allclose(fast.crowd.position, physics.crowd.position, atol=1e-3)  # the base settles by mm


def test_the_episode_length_given_to_gym_make_is_the_one_used():
    import gymnasium as gym

    env = gym.make("AriSocialNav-v0", episode_steps=210)  # longer than the old registered TimeLimit (200)
    env.reset(seed=0)
    still = np.zeros(env.action_space.shape)
    steps, terminated, truncated, info = 0, False, False, {}
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(still)
        steps += 1
    assert (steps, terminated, truncated) == (210, False, True)
    assert "metrics" in info  # emitted when the episode is truncated too


@pytest.mark.parametrize("env_id", ENVS)
def test_set_task_reaches_the_env_through_gymnasium_wrappers(env_id):
    from gymnasium.wrappers import RecordEpisodeStatistics, TimeLimit

    from ari_twin.learning.envs import set_task

    env = RecordEpisodeStatistics(TimeLimit(gym.make(env_id), 50))
    components = len(env.unwrapped.components)
    task = ConvexTask((1.0,) + (0.0,) * (components - 1))
    set_task(env, task)
    assert env.unwrapped.task is task
    env.reset(seed=0, options={"task": ConvexTask((0.0,) * (components - 1) + (1.0,))})
    assert env.unwrapped.task.weights[-1] == 1.0


@pytest.mark.parametrize("name", ["gaze", "social-nav"])
def test_normalised_components_reach_the_task_in_0_1_and_the_ranges_bound_them(name):
    """With normalised_components the task sees (c - low) / (high - low); every observed component lies in range."""
    from ari_twin.learning.envs.reward_families import sample_mlp_task

    env = make_ari_env(name, normalised_components=True)
    env.set_task(sample_mlp_task(np.random.default_rng(3), len(env.components)))
    low, high = env.component_ranges().T
    env.reset(seed=4)
    rng = np.random.default_rng(5)
    for _ in range(60):
        _, reward, *_, info = env.step(rng.uniform(-1, 1, 2))
        c = np.array(list(info["reward_components"].values()))
        assert (c >= low - 1e-9).all() and (c <= high + 1e-9).all()
        assert reward == pytest.approx(env.task((c - low) / (high - low)))


def test_the_d65_gaze_scene_sees_0_4_by_0_3_of_the_scene_and_counts_t_p_in_frames():
    env = AriGazeEnv(scene="d6.5", task=ConvexTask((1.0, 0.0, 0.0)))
    scene = env.scene
    width = np.subtract(*scene.azimuth_range_rad[::-1])
    height = np.subtract(*scene.elevation_range_rad[::-1])
    assert 2 * scene.horizontal_fov_rad / width == pytest.approx(0.4)
    assert scene.vertical_fov_rad / height == pytest.approx(0.3)
    assert scene.pan_range_rad == AriGazeEnv().scene.pan_range_rad  # the same head, a narrower lens
    kept = []
    for seed in range(6):  # one person: each step they stay in view earns exactly 2 - exp(-1 frame)
        env = AriGazeEnv(scene="d6.5", num_people=1, groups=0, task=ConvexTask((1.0, 0.0, 0.0)))
        _, info = env.reset(seed=seed)
        before = info["faces_in_view"]
        for _ in range(40):
            _, reward, *_, info = env.step(np.zeros(2))
            if before and info["faces_in_view"]:
                kept.append(reward)
            before = info["faces_in_view"]
    assert kept
    np.testing.assert_allclose(kept, 2 - np.exp(-1.0), atol=1e-12)


def test_the_robot_frame_observation_is_the_world_one_seen_from_ari():
    world, robot = AriSocialNavEnv(), AriSocialNavEnv(frame="robot")
    for env in (world, robot):
        env.reset(seed=3)
        for _ in range(8):
            obs = env.step(np.array([0.6, 0.8]))[0]
        env.last = obs
    n = world.config.num_people
    x, y, yaw = world.twin.robot_pose()
    c, s = np.cos(yaw), np.sin(yaw)
    to_local = np.array([[c, -s], [s, c]])  # columns: ARI's x and y axes in the world
    people_world, people_robot = world.last[: 2 * n].reshape(n, 2), robot.last[: 2 * n].reshape(n, 2)
    np.testing.assert_allclose(people_robot, (people_world - [x, y]) @ to_local, atol=1e-4)
    np.testing.assert_allclose(robot.last[-2:], (world.last[-2:] - [x, y]) @ to_local, atol=1e-4)
    velocity_world, velocity_robot = (o[2 * n : 4 * n].reshape(n, 2) for o in (world.last, robot.last))
    np.testing.assert_allclose(velocity_robot, velocity_world @ to_local, atol=1e-4)
    np.testing.assert_allclose(robot.last[6 * n : 6 * n + 6], world.last[6 * n : 6 * n + 6])  # ARI's own state
    start, _ = AriSocialNavEnv(frame="robot").reset(seed=3)
    assert start[-2] > 11.5  # at the start ARI faces the far wall, where the goal lies (x in [0, 2]): ahead
