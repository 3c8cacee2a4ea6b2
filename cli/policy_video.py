"""`ari-twin run-policy`: a trained PEARL policy drives ARI in the physics twin, rendered to MP4.

The policy first adapts to the task as in meta-testing (200 exploration steps with z from the prior,
then z = the posterior mean), then plays one episode that is recorded: for gaze the head camera
(landmarks the environment sees drawn on it) beside the room's overview camera and the sound map; for
social navigation the torso fisheye beside the overview. The reward components and the return are
written on every frame. People are integrated at 25 Hz here (training uses 5 Hz) so that they move
smoothly on video.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.cli.render import PANEL_HEIGHT, ari_camera
from ari_twin.learning.envs import ARI_ENVS, make_ari_env
from ari_twin.learning.envs.reward_families import parse_task_spec
from ari_twin.learning.experiments.meta_rl import infer_task
from ari_twin.learning.rl.checkpoint import CheckpointError
from ari_twin.learning.rl.pearl import PEARL
from ari_twin.learning.rl.spaces import box_size
from ari_twin.sim.video import OffscreenRenderer, write_video

VIDEO_PEOPLE_DT_S = 0.04
FRAMES_PER_STEP = 5  # 0.2 s steps at 25 frames per second


@dataclass(frozen=True, kw_only=True)
class PolicyRun:
    """What to run: checkpoint, environment name, task spec (None: the family's first seeded task), seed."""

    checkpoint: Path
    env: str
    task: str | None = None
    seed: int = 0
    exploration_steps: int = 200
    episode_steps: int | None = None  # None: the environment's (200)


def load_policy_for(checkpoint: Path, env_name: str) -> tuple[PEARL, dict]:
    """The agent and its metadata; CheckpointError if it was trained on another environment."""
    if env_name not in ARI_ENVS:
        raise ConfigError(f"unknown environment '{env_name}'; valid: {', '.join(ARI_ENVS)}")
    agent, metadata = PEARL.from_policy(checkpoint)
    if metadata.get("env") != env_name:
        raise CheckpointError(
            f"checkpoint {checkpoint} was trained on '{metadata.get('env')}', not '{env_name}'; "
            f"pass --env {metadata.get('env')}"
        )
    return agent, metadata


def _reward_components(env_name: str) -> int:
    """How many reward components the environment's tasks combine (its class's `components`)."""
    module, _, name = ARI_ENVS[env_name].partition(":")
    return len(getattr(importlib.import_module(module), name).components)


def run_policy(run: PolicyRun, out: Path) -> tuple[Path, dict]:
    """Adapt, play one rendered episode in the physics fidelity; returns the video path and the episode summary."""
    agent, metadata = load_policy_for(run.checkpoint, run.env)
    family = metadata.get("family", "convex")
    task = parse_task_spec(run.task or f"{family}-seed:0", _reward_components(run.env))  # before any work
    options = {"episode_steps": run.episode_steps} if run.episode_steps else {}
    env = make_ari_env(run.env, fidelity="physics", family=family, people_dt_s=VIDEO_PEOPLE_DT_S, **options)
    if box_size(env.observation_space) != agent.observations:
        raise CheckpointError(
            f"checkpoint {run.checkpoint} expects {agent.observations} observations, {run.env} gives "
            f"{box_size(env.observation_space)}"
        )
    env.set_task(task)
    env.reset(seed=run.seed)
    z, _ = infer_task(agent, env, run.exploration_steps, np.random.default_rng(run.seed))
    world = env.physics_world
    overview = OffscreenRenderer(world.model, 800, PANEL_HEIGHT)
    camera = ari_camera(world.model, env.video_camera)
    frames: list[np.ndarray] = []
    shown = EpisodeText()
    periods_per_frame = round(env.config.step_s / FRAMES_PER_STEP / world.config.control_dt_s)
    periods = 0

    def record() -> None:
        nonlocal periods
        if periods % periods_per_frame == 0:
            robot_view, *extra = env.video_panels(camera.render(world.data))
            frames.append(shown.write_on(np.hstack([robot_view, overview.render(world.data, "overview"), *extra])))
        periods += 1

    obs, _ = env.reset(seed=run.seed + 1)
    done, metrics = False, {}
    try:
        with world.sim.attached(after_control_period=record):
            while not done:
                obs, reward, terminated, truncated, info = env.step(agent.act(obs, z, deterministic=True))
                shown.step += 1
                shown.total_return += float(reward)
                shown.components = info["reward_components"]
                metrics = info.get("metrics", {})
                done = terminated or truncated
        path = write_video(out, len(frames), lambda i: frames[i], FRAMES_PER_STEP / env.config.step_s, out.name)
    finally:
        overview.close()
        camera.close()
    summary = {"return": shown.total_return, "steps": shown.step, "task": task.to_dict(), "z": z.tolist()}
    return path, {**summary, **({"metrics": metrics} if metrics else {})}


@dataclass
class EpisodeText:
    """What is written on every frame: the step, the return so far and the last reward components."""

    step: int = 0
    total_return: float = 0.0
    components: dict[str, float] = field(default_factory=dict)

    def write_on(self, frame: np.ndarray) -> np.ndarray:
        """`frame` (H, W, 3) with the text drawn in its top-left corner (in place; returned)."""
        lines = [f"step {self.step}  return {self.total_return:.1f}"]
        lines += [f"R_{name} {value:+.2f}" for name, value in self.components.items()]
        for k, text in enumerate(lines):
            origin = (10, 24 + 22 * k)
            cv2.putText(frame, text, origin, cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 2, cv2.LINE_AA)
        return frame
