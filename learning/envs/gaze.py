"""`AriGaze-v0`: ARI's head looks at the people of a room (D6.5 section 5.1.3, gaze control).

ARI stands at (14, 5) facing the reception room; 5 people walk, gather in conversation groups and talk.
- Action (2,) in [-1, 1]: pan and tilt rates; at full command the field of view moves 0.16 and 0.11 in
  normalised scene coordinates per step (see `head_view`). Tilt is positive looking down (the vendor's
  sign). A step lasts `step_s` = 0.2 s; an episode 200 steps (40 s).
- Observation (996,) float32, concatenated: 18 landmark heatmaps 7 x 7 of the people in the head
  camera's field of view (COCO-18 order, rows down the image), the 14 x 8 sound-source map over the
  whole scene (azimuth bins from right to left, elevation bins from down to up), pan and tilt [rad].
  `split_observation` takes it apart.
- Reward components (eqs. 5.23-5.25), in `info["reward_components"]` every step:
  R_vis = sum over people whose face is in view of 2 - exp(-t_p), t_p [s] since last seen (inf if never);
  R_aud = 0 if nobody speaks, -0.5 if all speakers are out of view, else 2 |speakers in view|;
  R_mov = -16 |a|. The task (a convex or random-MLP combination) turns them into the reward.
Observation variants (`GazeConfig.observation`): "projected" (default) makes the heatmaps from the people's
landmarks projected into the head camera (geometric visibility, no rendering); "perceived" (physics fidelity
only) from what the perception network finds in the rendered head-camera image (`perceived_view`); "blind"
leaves them empty (an ablation: what a policy does without the landmarks). The reward is scored on the true
landmarks in every variant.
Scene variants (`GazeConfig.scene`): "ari" (default) is ARI's real head camera, 80 x 64.4 deg, which sees
0.70 x 0.62 of the 2 x 1 scene; "d6.5" is the deliverable's camera, 0.4 x 0.3 of the scene, with t_p
counted in frames (steps) as D6.5 does, so that a person kept in view earns 2 - exp(-1) = 1.63 a step
(1.18 with t_p in seconds).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import cv2
import gymnasium as gym
import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.diff_drive import Twist
from ari_twin.learning.envs.head_view import (
    HEATMAP_CELLS,
    SOUND_MAP_BINS,
    CameraView,
    GazeScene,
    facing_camera,
    landmark_heatmaps,
    view_points,
)
from ari_twin.learning.envs.perceived_view import PerceivedView
from ari_twin.learning.envs.reward_families import Task
from ari_twin.learning.envs.twin_env import TwinEnv, TwinEnvConfig
from ari_twin.sim.audio import SoundMap, sound_map
from ari_twin.sim.overlays import sound_panel
from ari_twin.sim.people.avatar import LANDMARK_NAMES
from ari_twin.sim.world import WorldConfig

COMPONENTS = ("vis", "aud", "mov")
OBSERVATIONS = ("projected", "perceived", "blind")
D65_FOV_SCENE = (0.4, 0.3)  # D6.5: the head camera's field of view in the 2 x 1 normalised scene
MOVEMENT_GAIN = 16.0  # K_mov of eq. 5.25
_EARS = [LANDMARK_NAMES.index("right_ear"), LANDMARK_NAMES.index("left_ear")]
_NOSE = LANDMARK_NAMES.index("nose")
HEATMAP_SIZE = len(LANDMARK_NAMES) * HEATMAP_CELLS**2
SOUND_SIZE = SOUND_MAP_BINS[0] * SOUND_MAP_BINS[1]


@dataclass(frozen=True, kw_only=True)
class GazeConfig(TwinEnvConfig):
    """The gaze environment: TwinEnvConfig's fields and the conversation groups."""

    groups: int = 2  # conversation groups at the start (speech happens in groups)
    scene: Literal["ari", "d6.5"] = "ari"  # ARI's real head camera, or D6.5's field of view with t_p in frames
    observation: Literal["projected", "perceived", "blind"] = "projected"  # the heatmaps' source (module docstring)
    perception_weights: str | None = None  # the network of observation="perceived" (None: perceived_view's)

    def check(self) -> None:
        """Raise ConfigError naming the bad field."""
        super().check()
        if self.observation not in OBSERVATIONS:
            raise ConfigError(f"unknown observation '{self.observation}'; valid: {', '.join(OBSERVATIONS)}")
        if self.observation == "perceived" and self.fidelity != "physics":
            raise ConfigError("observation='perceived' renders the head camera: it needs fidelity='physics'")
        if self.observation == "perceived" and self.scene != "ari":
            raise ConfigError("observation='perceived' sees through ARI's own head camera: it needs scene='ari'")

    def gaze_scene(self) -> GazeScene:
        """The head's reach and the camera's field of view of this variant."""
        if self.scene == "d6.5":
            return GazeScene.with_fov_fraction(D65_FOV_SCENE[0] / 2, D65_FOV_SCENE[1])
        return GazeScene()

    def world(self) -> WorldConfig:
        """The world both fidelities build: the reception scenario, ARI at (14, 5) facing the room."""
        return WorldConfig(
            scenario="reception",
            num_people=self.num_people,
            groups=self.groups,
            people_dt_s=self.people_dt_s,
            seed=self.world_seed,
        )


def gaze_reward_components(
    faces_in_view: np.ndarray, speaking: np.ndarray, since_seen: np.ndarray, action: np.ndarray
) -> np.ndarray:
    """(R_vis, R_aud, R_mov) from per-person flags (N,), time since each was last seen (N,) [s, or steps in the
    d6.5 scene], action (2,)."""
    r_vis = float(np.sum(2.0 - np.exp(-since_seen[faces_in_view])))
    heard_in_view = int(np.sum(speaking & faces_in_view))
    r_aud = 0.0 if not speaking.any() else (2.0 * heard_in_view if heard_in_view else -0.5)
    r_mov = -MOVEMENT_GAIN * float(np.hypot(*action))
    return np.array([r_vis, r_aud, r_mov])


def split_observation(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heatmaps (18, 7, 7), sound map (14, 8) and (pan, tilt) from an observation (996,)."""
    heatmaps = obs[:HEATMAP_SIZE].reshape(len(LANDMARK_NAMES), HEATMAP_CELLS, HEATMAP_CELLS)
    sound = obs[HEATMAP_SIZE : HEATMAP_SIZE + SOUND_SIZE].reshape(SOUND_MAP_BINS)
    return heatmaps, sound, obs[HEATMAP_SIZE + SOUND_SIZE :]


class AriGazeEnv(TwinEnv):
    """Gaze control on the twin; keyword options override GazeConfig fields (e.g. fidelity="physics")."""

    metadata = {"render_modes": []}  # noqa: RUF012  (gymnasium declares it per instance)
    components = COMPONENTS
    video_camera = "head"
    config: GazeConfig

    def __init__(self, config: GazeConfig | None = None, task: Task | None = None, **options: Any) -> None:
        super().__init__(config or GazeConfig(), task, options)
        self.scene = self.config.gaze_scene()
        self._sound = self.scene.sound_map_config()
        self._sound.validate()
        size = HEATMAP_SIZE + SOUND_SIZE + 2
        low = np.zeros(size, np.float32)
        high = np.ones(size, np.float32)
        low[-2:], high[-2:] = -np.pi, np.pi
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self._last_seen_s = np.full(self.config.num_people, -np.inf)
        self.view: CameraView | None = None  # the last step's view of every person's landmarks (for videos)
        self.sound: SoundMap | None = None  # the last step's sound map
        self.perceived: PerceivedView | None = None
        if self.config.observation == "perceived":
            self.perceived = PerceivedView(self.physics_world.model, self.scene, self.config.perception_weights)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """New people placement drawn from the env's generator; options={"task": task} switches the task."""
        self._begin_episode(seed, options)
        self._last_seen_s[:] = -np.inf
        obs, faces_in_view = self._observe()
        self._last_seen_s[faces_in_view] = 0.0
        return obs, {"faces_in_view": int(faces_in_view.sum())}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Turn the head for one step, move the people, and score the new view."""
        a = np.clip(np.asarray(action, float), -1.0, 1.0)
        if a.shape != (2,) or not np.isfinite(a).all():
            raise ValueError(f"AriGaze-v0 action must be 2 finite numbers (pan, tilt rates), got {action!r}")
        self.twin.step(a * self.scene.max_step_rad / self.config.step_s, Twist(0.0, 0.0))
        truncated = self._tick()
        now = self._steps * (1.0 if self.config.scene == "d6.5" else self.config.step_s)  # t_p's clock
        obs, faces_in_view = self._observe()
        speaking = self.twin.crowd.speaking.copy()
        components = gaze_reward_components(faces_in_view, speaking, now - self._last_seen_s, a)
        self._last_seen_s[faces_in_view] = now
        info = {
            "reward_components": dict(zip(COMPONENTS, components.tolist())),
            "faces_in_view": int(faces_in_view.sum()),
            "speakers": int(speaking.sum()),
            "speakers_in_view": int((speaking & faces_in_view).sum()),
        }
        return obs, self.reward(components), False, truncated, info

    def component_ranges(self) -> np.ndarray:
        """(3, 2): R_vis in [0, 2 N], R_aud in [-0.5, 2 N], R_mov in [-16 sqrt(2), 0] for N people."""
        n = self.config.num_people
        return np.array([[0.0, 2.0 * n], [-0.5, 2.0 * n], [-MOVEMENT_GAIN * np.sqrt(2.0), 0.0]])

    def _observe(self) -> tuple[np.ndarray, np.ndarray]:
        """The observation (996,) and which people's faces are in view (N,)."""
        twin = self.twin
        position, rotation = twin.head_camera()
        landmarks = twin.landmarks()  # (N, 18, 3)
        head_centres = landmarks[:, _EARS].mean(axis=1, keepdims=True)
        crowd = twin.crowd
        view = view_points(
            position, rotation, np.concatenate([landmarks, head_centres], 1), crowd.position, twin.heights_m, self.scene
        )
        seen = view.visible[:, :-1] & facing_camera(position, landmarks, twin.head_yaw_world())
        if self.perceived is not None:
            self.view = self.perceived(self.physics_world.data)
        elif self.config.observation == "blind":
            self.view = CameraView(view.image_xy[:0, :-1], seen[:0])
        else:
            self.view = CameraView(view.image_xy[:, :-1], seen)
        self.sound = heard = sound_map(
            self._sound,
            landmarks[:, _NOSE],
            np.arange(len(landmarks)),
            crowd.speaking,
            tuple(twin.robot_pose()),
            self.np_random,
        )
        obs = np.concatenate([landmark_heatmaps(self.view).ravel(), heard.heatmap.ravel(), twin.head_angles()])
        return obs.astype(np.float32), view.visible[:, -1]

    def close(self) -> None:
        """Release the perceived view's camera (if any)."""
        if self.perceived is not None:
            self.perceived.close()
            self.perceived = None
        super().close()

    def video_panels(self, camera_image: np.ndarray) -> list[np.ndarray]:
        """The head camera with the landmarks the environment sees drawn on, and the sound map over the scene."""
        image = camera_image.copy()
        if self.view is not None:
            h, w = image.shape[:2]
            pixels = (self.view.image_xy + 1.0) / 2.0 * [w, h]
            for person, person_pixels in enumerate(pixels):
                for k in np.flatnonzero(self.view.visible[person]):
                    x, y = person_pixels[k]
                    cv2.circle(image, (int(x), int(y)), 4, (255, 255, 0), -1, cv2.LINE_AA)
        panels = [image]
        if self.sound is not None:
            panels.append(sound_panel(self.sound, self._sound, 300, image.shape[0]))
        return panels
