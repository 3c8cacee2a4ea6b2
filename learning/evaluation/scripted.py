"""Scripted reference policies of the ARI environments, named, each a small controller of the observation.

A scripted policy maps an observation to an action in [-1, 1]^2; `reset(seed)` starts an episode (the
random policy draws from that seed; the sweep restarts its direction). Names are "kind" or
"kind:p1,p2" (the parameters of `kind`); `library(env)` lists every policy the headroom check and the
references draw from, `scripted_policy(env, name)` builds one by name ("kind" alone: its default).

Gaze (observation: heatmaps, sound map, pan/tilt; `gaze.split_observation`):
- still; random; rate:p,t (a constant pan and tilt rate: pushes the head to its limits and holds it there);
  look-at:pan,tilt [rad] (go there, then hold still); sweep:s (pan between the limits at rate s, tilt level);
  track-faces:g (centre the faces in view, gain g of the step that would centre them); turn-to-sound:g (turn
  toward the loudest direction of the sound map); attend:g (turn to sound while someone speaks, else track faces).
Social navigation (observation: people, ARI's twist, pose, goal; `social_nav`):
- still; random; go-to-goal:s (turn toward the goal, drive at fraction s of full speed when facing it);
  go-to-goal-stop:s (the same, stopping inside the goal radius); social-go-to-goal:s (the goal direction bent
  away from people nearer than 2 m); flee:s (drive away from the nearest person).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.base.geometry import local_to_world
from ari_twin.learning.envs.gaze import AriGazeEnv, split_observation
from ari_twin.learning.envs.social_nav import STOP_RADIUS_M, AriSocialNavEnv, drive_toward, go_to_goal
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.sim.people.avatar import LANDMARK_NAMES

_FACE = [LANDMARK_NAMES.index(n) for n in ("nose", "right_eye", "left_eye")]
SOUND_THRESHOLD = 0.5  # a sound-map peak above this is a speaker (the map peaks at 1 when anyone speaks)
PERSONAL_SPACE_M = 2.0  # social-go-to-goal bends away from people nearer than this
HOLD_RAD = 1e-3  # a head this close to its target holds still (the observation is float32)


@dataclass
class ScriptedPolicy:
    """A named controller: `act(obs) -> action (2,)`; `start(seed)` is called at each episode's reset."""

    name: str
    act: Callable[[np.ndarray], np.ndarray]
    start: Callable[[int], None] = field(default=lambda seed: None)

    def reset(self, seed: int) -> None:
        """Start an episode on world `seed`."""
        self.start(seed)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.clip(self.act(obs), -1.0, 1.0)


def _random(name: str) -> ScriptedPolicy:
    """Uniform actions drawn from the episode's own stream (common random numbers across methods)."""
    rng = [np.random.default_rng(0)]

    def start(seed: int) -> None:
        rng[0] = np.random.default_rng([seed, 0x5EED])

    return ScriptedPolicy(name, lambda _: rng[0].uniform(-1, 1, 2), start)


def _still(name: str) -> ScriptedPolicy:
    return ScriptedPolicy(name, lambda _: np.zeros(2))


class _Gaze:
    """Gaze controllers on an AriGazeEnv's scene (field of view, head range, sound-map extent)."""

    def __init__(self, env: AriGazeEnv) -> None:
        self.scene = env.scene
        self.sound = env.scene.sound_map_config()
        self.step = env.scene.max_step_rad

    def toward(self, obs: np.ndarray, pan: float, tilt: float, gain: float) -> np.ndarray:
        """The rate that moves the head a fraction `gain` of the way to (pan, tilt) in one step."""
        current = split_observation(obs)[2]
        target = np.clip([pan, tilt], *np.transpose([self.scene.pan_range_rad, self.scene.tilt_range_rad]))
        error = np.where(np.abs(target - current) < HOLD_RAD, 0.0, target - current)
        return gain * error / self.step

    def faces(self, obs: np.ndarray, gain: float) -> np.ndarray | None:
        """The rate that centres the faces in view (None if no face is seen)."""
        heatmaps, _, head = split_observation(obs)
        weight = heatmaps[_FACE].sum(axis=0)  # (7, 7), rows image y down
        if weight.sum() < 0.5:
            return None
        centres = -1.0 + (2 * np.arange(weight.shape[0]) + 1) / weight.shape[0]
        x = float((weight.sum(axis=0) * centres).sum() / weight.sum())
        y = float((weight.sum(axis=1) * centres).sum() / weight.sum())
        offset = np.array([-x * self.scene.horizontal_fov_rad / 2, y * self.scene.vertical_fov_rad / 2])
        target = head + offset
        return self.toward(obs, float(target[0]), float(target[1]), gain)

    def speaker(self, obs: np.ndarray, gain: float) -> np.ndarray | None:
        """The rate toward the loudest direction of the sound map (None if nobody is heard)."""
        sound = split_observation(obs)[1]
        if sound.max() < SOUND_THRESHOLD:
            return None
        i, j = np.unravel_index(int(sound.argmax()), sound.shape)
        (a0, a1), (e0, e1) = self.sound.azimuth_range_rad, self.sound.elevation_range_rad
        azimuth = a0 + (i + 0.5) * (a1 - a0) / sound.shape[0]  # bins from right to left
        elevation = e0 + (j + 0.5) * (e1 - e0) / sound.shape[1]  # bins from down to up
        return self.toward(obs, azimuth, -elevation, gain)  # tilt is positive looking down

    def sweeper(self, name: str, speed: float) -> ScriptedPolicy:
        direction = [1.0]
        low, high = self.scene.pan_range_rad

        def act(obs: np.ndarray) -> np.ndarray:
            pan = split_observation(obs)[2][0]
            if pan > high - self.step[0] * speed:
                direction[0] = -1.0
            elif pan < low + self.step[0] * speed:
                direction[0] = 1.0
            return np.array([direction[0] * speed, self.toward(obs, 0.0, 0.0, 1.0)[1]])

        return ScriptedPolicy(name, act, lambda seed: direction.__setitem__(0, 1.0))


def _gaze_policy(env: AriGazeEnv, name: str, kind: str, p: list[float]) -> ScriptedPolicy:
    gaze = _Gaze(env)
    hold = np.zeros(2)
    if kind == "rate":
        return ScriptedPolicy(name, lambda _: np.array(p[:2]))
    if kind == "look-at":
        return ScriptedPolicy(name, lambda obs: gaze.toward(obs, p[0], p[1], 1.0))
    if kind == "sweep":
        return gaze.sweeper(name, p[0])
    if kind == "track-faces":
        return ScriptedPolicy(name, lambda obs: _first(gaze.faces(obs, p[0]), hold))
    if kind == "turn-to-sound":
        return ScriptedPolicy(name, lambda obs: _first(gaze.speaker(obs, p[0]), hold))
    if kind == "attend":
        return ScriptedPolicy(name, lambda obs: _first(gaze.speaker(obs, p[0]), gaze.faces(obs, p[0]), hold))
    raise ConfigError(f"unknown gaze policy '{name}'; valid kinds: {', '.join(GAZE_DEFAULTS)}")


def _first(*choices: np.ndarray | None) -> np.ndarray:
    """The first action that is not None."""
    return next(c for c in choices if c is not None)


def _nav_parts(obs: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """People positions (N, 2), ARI's pose (x, y, yaw) and the goal (2,), in the room's frame, from a
    navigation observation given in `frame` ("world" or "robot")."""
    n = (len(obs) - 8) // 6
    robot = obs[6 * n : 6 * n + 6]
    pose = np.array([robot[2], robot[3], np.arctan2(robot[5], robot[4])])
    people, goal = obs[: 2 * n].reshape(n, 2), obs[-2:]
    if frame == "robot":
        people, goal = local_to_world(pose, people), local_to_world(pose, goal)
    return people, pose, goal


def _nav_policy(name: str, kind: str, p: list[float], frame: str) -> ScriptedPolicy:
    speed = p[0]

    def go(obs: np.ndarray, stop: bool, social: bool) -> np.ndarray:
        people, pose, goal = _nav_parts(obs, frame)
        to_goal = goal - pose[:2]
        if not social:
            return go_to_goal(pose, goal, speed) if stop else drive_toward(pose, to_goal, speed)
        if np.hypot(*to_goal) < STOP_RADIUS_M:  # social-go-to-goal stops at the goal too
            return np.zeros(2)
        direction = to_goal / max(np.hypot(*to_goal), 1e-9)
        if len(people):
            away = pose[:2] - people
            distance = np.maximum(np.hypot(*away.T), 1e-6)
            push = ((PERSONAL_SPACE_M / distance - 1.0).clip(0)[:, None] * away / distance[:, None]).sum(axis=0)
            direction = direction + push
        return drive_toward(pose, direction, speed)

    def flee(obs: np.ndarray) -> np.ndarray:
        people, pose, _ = _nav_parts(obs, frame)
        nearest = people[np.argmin(np.hypot(*(people - pose[:2]).T))] if len(people) else pose[:2] - 1.0
        return drive_toward(pose, pose[:2] - nearest, speed)

    if kind in ("go-to-goal", "go-to-goal-stop", "social-go-to-goal"):
        stop, social = kind != "go-to-goal", kind == "social-go-to-goal"
        return ScriptedPolicy(name, lambda obs: go(obs, stop, social))
    if kind == "flee":
        return ScriptedPolicy(name, flee)
    raise ConfigError(f"unknown navigation policy '{name}'; valid kinds: {', '.join(NAV_DEFAULTS)}")


GAZE_DEFAULTS = {
    "still": (),
    "random": (),
    "rate": (1.0, 0.0),
    "look-at": (0.0, 0.0),
    "sweep": (1.0,),
    "track-faces": (1.0,),
    "turn-to-sound": (1.0,),
    "attend": (1.0,),
}
NAV_DEFAULTS = {
    "still": (),
    "random": (),
    "go-to-goal": (1.0,),
    "go-to-goal-stop": (1.0,),
    "social-go-to-goal": (1.0,),
    "flee": (1.0,),
}


# The best fixed scripted policy of each reward family, chosen on the selection worlds by the headroom check
# (`python -m ari_twin.learning.experiments.headroom`, results/headroom/headroom.json; a test keeps them equal).
BEST_FIXED = {
    "gaze-convex": "still",
    "gaze-convex-d6.5": "still",
    "gaze-mlp": "rate:0,1",
    "gaze-mlp-normalised": "rate:-1,1",
    "nav-convex": "go-to-goal:0.6",
    "nav-convex-robot-frame": "go-to-goal-stop:1",
}


def scripted_policy(env: TwinEnv, name: str) -> ScriptedPolicy:
    """The scripted policy `name` ("kind" or "kind:p1,p2") for `env`; ConfigError names what is wrong."""
    kind, _, values = name.partition(":")
    defaults = GAZE_DEFAULTS if isinstance(env, AriGazeEnv) else NAV_DEFAULTS
    if kind not in defaults:
        raise ConfigError(f"unknown scripted policy '{name}'; valid kinds: {', '.join(defaults)}")
    try:
        p = [float(v) for v in values.split(",")] if values else list(defaults[kind])
    except ValueError:
        raise ConfigError(f"scripted policy '{name}': parameters must be numbers") from None
    if len(p) != len(defaults[kind]) or not np.isfinite(p).all():
        raise ConfigError(f"scripted policy '{name}' takes {len(defaults[kind])} finite parameter(s)")
    if kind == "still":
        return _still(name)
    if kind == "random":
        return _random(name)
    if isinstance(env, AriGazeEnv):
        return _gaze_policy(env, name, kind, p)
    if isinstance(env, AriSocialNavEnv):
        if env.config.residual:
            raise ConfigError(f"scripted policy '{name}' acts on plain actions; run it on an env without residual")
        return _nav_policy(name, kind, p, env.config.frame)
    raise ConfigError(f"no scripted policies for {type(env).__name__}")


def library(env: TwinEnv) -> list[str]:
    """The names of every scripted policy the headroom check compares on `env` (random excluded: a reference)."""
    if isinstance(env, AriGazeEnv):
        rates = [f"rate:{p:g},{t:g}" for p in (-1, -0.3, 0, 0.3, 1) for t in (-1, 0, 1) if (p, t) != (0, 0)]
        looks = [f"look-at:{p:g},{t:g}" for p in (-1.0, -0.5, 0.0, 0.5, 1.0) for t in (-0.2, 0.0, 0.3)]
        gains = [f"{kind}:{g:g}" for kind in ("track-faces", "turn-to-sound", "attend") for g in (0.1, 0.3, 1.0)]
        return ["still", *rates, *looks, "sweep:0.3", "sweep:1", *gains]
    speeds = (0.3, 0.6, 1.0)
    kinds = ("go-to-goal", "go-to-goal-stop", "social-go-to-goal", "flee")
    return ["still", *[f"{kind}:{s:g}" for kind in kinds for s in speeds]]
