"""`ari-twin run-policy`: a trained PEARL policy or a scripted reference on ARI, scored or on video.

Both kinds go through the same path: the reward family (the checkpoint's experiment, `--family`, or the
default for the environment and task), the task, then episodes on the common evaluation worlds of
`--seed` (`evaluation.episodes.world_seeds`), so that a checkpoint and `--scripted` references given the
same `--seed` and `--task` meet the same people. A checkpoint first adapts as in meta-testing (200
exploration steps with z from the prior on exploration worlds, then z = the posterior mean).
Scoring runs the fast fidelity; a video is one episode in the physics fidelity: for gaze the head camera
(the landmarks the environment sees drawn on it) beside the room's overview camera and the sound map, for
navigation the torso fisheye beside the overview, with the reward components and return on every frame.
People are integrated at 25 Hz on video (5 Hz in training and scoring) so that they move smoothly.
With `perceived` (gaze only) the heatmaps come from the perception network on the rendered head camera
(`learning.envs.perceived_view`), so scoring runs the physics fidelity too, and the video draws the
landmarks the network found.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from tqdm import tqdm

from ari_twin.base.errors import ConfigError
from ari_twin.cli.render import PANEL_HEIGHT
from ari_twin.learning.envs import ari_env_class
from ari_twin.learning.envs.reward_families import parse_task_spec
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.learning.evaluation.episodes import Policy, run_episode, world_seeds
from ari_twin.learning.evaluation.policies import adapt, check_fits, family_name, load_pearl, reference_policy
from ari_twin.learning.experiments.families import FAMILIES, reference_family
from ari_twin.sim.video import OffscreenRenderer, write_video
from ari_twin.sim.world import ari_camera

VIDEO_PEOPLE_DT_S = 0.04
FRAMES_PER_STEP = 5  # 0.2 s steps at 25 frames per second


@dataclass(frozen=True, kw_only=True)
class PolicyRun:
    """What to run: a checkpoint or a scripted policy name, environment, task spec (None: the family's
    first seeded task), reward family (None: see the module docstring), seed of the worlds."""

    env: str
    checkpoint: Path | None = None
    scripted: str | None = None
    task: str | None = None
    family: str | None = None
    seed: int = 0
    exploration_steps: int = 200
    episode_steps: int | None = None  # None: the environment's (200)
    perceived: bool = False  # gaze: heatmaps from the perception network (physics fidelity)

    def observation_options(self) -> dict[str, Any]:
        """The env options of `perceived`; ConfigError for an environment without it."""
        if not self.perceived:
            return {}
        if self.env != "gaze":
            raise ConfigError(f"--perceived is for --env gaze (its landmark heatmaps), not {self.env}")
        return {"fidelity": "physics", "observation": "perceived"}


def prepare(run: PolicyRun, **env_options: Any) -> tuple[TwinEnv, Policy, dict]:
    """The environment, the policy (adapted to the task if a checkpoint) and a description of the run;
    every input is checked before the environment is built."""
    if (run.checkpoint is None) == (run.scripted is None):
        raise ConfigError("give a CHECKPOINT or --scripted NAME (one of them)")
    agent, metadata = load_pearl(run.checkpoint, run.env) if run.checkpoint else (None, {})
    task_family = metadata.get("family") or (run.task or "convex").partition(":")[0].removesuffix("-seed")
    name = family_name(run.env, task_family if task_family in ("convex", "mlp") else "convex", run.family, metadata)
    if agent is None:  # a scripted policy acts on its family's plain env (a residual family's references)
        name = reference_family(name)
    family = FAMILIES[name]
    task = parse_task_spec(run.task or f"{family.family}-seed:0", len(ari_env_class(run.env).components))
    options = {"episode_steps": run.episode_steps} if run.episode_steps else {}
    env = family.make_env(task=task, **{**options, **run.observation_options(), **env_options})
    described = {"family": name, "task": task.to_dict(), "policy": run.scripted or str(run.checkpoint)}
    if agent is None:
        return env, reference_policy(env, str(run.scripted), name), described
    check_fits(agent, env, run.env, run.checkpoint or Path())
    policy, _ = adapt(agent, env, run.exploration_steps, run.seed, run.seed)
    return env, policy, {**described, "z": policy.z.tolist()}


def score(run: PolicyRun, episodes: int) -> dict:
    """{"episodes": [{"seed", "return", "reward_components", "metrics"}], "mean_return", ...} over `episodes`
    evaluation worlds of the run's seed (fast fidelity; physics with `perceived`)."""
    env, policy, described = prepare(run)
    seeds = world_seeds("evaluation", episodes, base=run.seed)
    records = [run_episode(env, policy, s).to_dict() for s in tqdm(seeds, desc="episodes", file=sys.stderr)]
    return {**described, "episodes": records, "mean_return": float(np.mean([r["return"] for r in records]))}


def record_video(run: PolicyRun, out: Path) -> tuple[Path, dict]:
    """One episode on the first evaluation world of the run's seed, physics fidelity, rendered to `out`."""
    env, policy, described = prepare(run, fidelity="physics", people_dt_s=VIDEO_PEOPLE_DT_S)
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

    seed = world_seeds("evaluation", 1, base=run.seed)[0]
    policy.reset(seed)
    obs, _ = env.reset(seed=seed)
    done, metrics = False, {}
    try:
        with world.sim.attached(after_control_period=record):
            while not done:
                obs, reward, terminated, truncated, info = env.step(policy(obs))
                shown.step += 1
                shown.total_return += float(reward)
                shown.components = info["reward_components"]
                metrics = info.get("metrics", {})
                done = terminated or truncated
        path = write_video(out, len(frames), lambda i: frames[i], FRAMES_PER_STEP / env.config.step_s, out.name)
    finally:
        overview.close()
        camera.close()
    summary = {**described, "seed": seed, "return": shown.total_return, "steps": shown.step}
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
