"""AriGaze-v0's perceived observation: the network's landmarks in the frame the projected ones use."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.gaze import HEATMAP_SIZE, AriGazeEnv
from ari_twin.learning.envs.head_view import view_points
from ari_twin.learning.envs.perceived_view import LANDMARK_SCORE, PerceivedView
from ari_twin.learning.experiments.perceived_gaze import analyse
from ari_twin.perception.decode import Detections
from ari_twin.perception.inference import DEFAULT_WEIGHTS


@pytest.fixture(scope="module")
def physics_env():
    env = AriGazeEnv(fidelity="physics")
    env.reset(seed=0)
    yield env
    env.close()


def test_a_detected_landmark_lands_where_the_projection_puts_it(physics_env):
    env = physics_env
    twin, world = env.twin, env.physics_world
    view = PerceivedView(world.model, env.scene, DEFAULT_WEIGHTS)
    try:
        position, rotation = twin.head_camera()
        landmarks = twin.landmarks()  # (N, 18, 3)
        projected = view_points(position, rotation, landmarks, twin.crowd.position, twin.heights_m, env.scene)
        optical = view.camera.world_to_optical(world.data, landmarks.reshape(-1, 3))
        pixels = view.camera.project(optical).reshape(*landmarks.shape[:2], 2)
        n = len(landmarks)
        scores = np.where(np.arange(18) % 2 == 0, 1.0, LANDMARK_SCORE / 2)[None].repeat(n, 0)
        detections = Detections(np.zeros((n, 4)), np.ones(n), np.zeros((n, 8)), pixels, scores)
        perceived = view.view_of(detections)
    finally:
        view.close()
    inside = projected.visible
    assert inside.any(), "the test world must show someone to the head camera"
    np.testing.assert_allclose(perceived.image_xy[inside], projected.image_xy[inside], atol=2e-3)
    np.testing.assert_array_equal(perceived.visible, scores >= LANDMARK_SCORE)


def _heatmaps(observation: str, steps: int) -> np.ndarray:
    """The heatmaps (steps + 1, 882) of one physics episode on world 0, the head panning to and fro."""
    env = AriGazeEnv(fidelity="physics", observation=observation)
    try:
        observations = [env.reset(seed=0)[0]]
        for t in range(steps):
            obs, reward, *_ = env.step(np.array([0.3 * np.sin(t / 5), 0.0]))
            assert env.observation_space.contains(obs) and np.isfinite(reward)
            observations.append(obs)
        if env.perceived is not None:
            assert env.perceived.frame is not None and env.perceived.frame.shape == (448, 597, 3)
    finally:
        env.close()
    return np.array(observations)[:, :HEATMAP_SIZE]


def test_the_head_network_sees_the_landmarks_where_they_are_projected_and_repeats_itself():
    perceived, projected = _heatmaps("perceived", 8), _heatmaps("projected", 8)
    np.testing.assert_array_equal(perceived, _heatmaps("perceived", 8))  # same seed, same observations
    assert projected.sum(axis=1).min() > 0, "world 0 must show someone to the head camera"
    cosine = (perceived * projected).sum(axis=1) / np.linalg.norm(perceived, axis=1) / np.linalg.norm(projected, axis=1)
    assert cosine.mean() > 0.75  # measured 0.91 over 30 steps of this episode


def test_a_blind_gaze_env_sees_no_landmarks_but_scores_the_same_world():
    seeing, blind = AriGazeEnv(), AriGazeEnv(observation="blind")
    for env in (seeing, blind):
        env.reset(seed=0)
    for _ in range(5):
        a, b = seeing.step(np.array([0.4, 0.0])), blind.step(np.array([0.4, 0.0]))
        assert not b[0][:HEATMAP_SIZE].any() and a[0][:HEATMAP_SIZE].any()
        np.testing.assert_array_equal(a[0][HEATMAP_SIZE:], b[0][HEATMAP_SIZE:])  # sound map and head angles
        assert a[1] == b[1]  # the same reward: scored on the true landmarks


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"observation": "perceived"}, "needs fidelity='physics'"),
        ({"observation": "perceived", "fidelity": "physics", "scene": "d6.5"}, "needs scene='ari'"),
        ({"observation": "seen"}, "unknown observation 'seen'"),
    ],
)
def test_a_perceived_observation_it_cannot_make_is_refused_before_the_twin_is_built(options, message):
    with pytest.raises(ConfigError, match=message):
        AriGazeEnv(**options)


def test_the_experiment_pairs_perceived_with_projected_returns_per_method():
    runs = {
        "still": {"projected": [[1.0, 2.0], [3.0, 4.0]]},
        "policy": {"projected": [[10.0, 12.0], [14.0, 16.0]], "perceived": [[9.0, 10.0], [14.0, 12.0]]},
    }
    methods = analyse(runs)
    assert methods["still"] == {"projected_mean": 2.5}
    test = methods["policy"]["perceived_minus_projected"]
    assert test["mean_difference"] == pytest.approx(-1.75) and test["n"] == 4
    assert methods["policy"]["perceived_mean"] == pytest.approx(11.25) and test["p_holm"] == test["p"]
    runs["policy"]["blind"] = [[0.0, 2.0], [4.0, 6.0]]  # 10 below projected everywhere: p = 0
    both = analyse(runs)["policy"]
    assert both["blind_minus_projected"]["mean_difference"] == -10.0 and both["blind_minus_projected"]["p_holm"] == 0
    assert both["perceived_minus_projected"]["p_holm"] == pytest.approx(test["p"])  # Holm: the larger p times 1
