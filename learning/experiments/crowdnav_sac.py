"""Our SAC learns to cross CrowdNav's circle on ARI's base (`AriCrowdNav-v0`, fast fidelity), checked against
the peer policies on the benchmark's own episodes.

Run: `python -m ari_twin.learning.experiments.crowdnav_sac [--steps 200000] [--env.visible true]
[--out results/crowdnav_sac]`; the same command resumes from `<out>/runs/` (the agent, the replay buffer
and the counters are checkpointed at the first episode end after every evaluation). `--warm-start DIR`
starts a new run from another run's checkpoint (its steps, replay, curve and best policy carry over), e.g. to
go on with another discount from the same point.
Training episodes are drawn from reset seeds 10^6 + episode index (never the benchmark's); every
`eval_every` steps the deterministic policy runs `validation_episodes` benchmark episodes of seed 1 and
the best (success, then time to goal) is kept as `policy_best.pt` (with `--env.shield true`, the agent trains
and is validated behind the safety shield). At the end the best policy runs the
benchmark's test episodes (seed 0, `test_episodes`, the episodes every peer policy ran) at the fast and the
physics fidelity: `results.json` has both with the fast-to-physics gap and McNemar's paired test of success
against each peer (from results/social_nav_bench/runs), `curve.png` the validation curve; with `shield`
(default) the same again for the policy behind the safety shield (`test_shielded`, `paired_shielded`, and how
many of its commands the shield replaced).
With `--publish true` the best policy is also copied to `results/checkpoints/nav_crowdnav_sac.pt`.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.jsonio import write_json
from ari_twin.learning.evaluation.statistics import holm_correct, mcnemar
from ari_twin.learning.experiments.entry import boolean, experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.social_nav_bench import setting_key
from ari_twin.learning.experiments.tensorboard import log_scalars, run_writer
from ari_twin.learning.navigation.bench import BenchSetting, bench
from ari_twin.learning.navigation.crowd_env import AriCrowdNavEnv, CrowdNavConfig, LearnedNavPolicy
from ari_twin.learning.navigation.crowd_rewards import check_weights
from ari_twin.learning.navigation.episode import STEP_S
from ari_twin.learning.navigation.peers import PEERS, NavPolicy
from ari_twin.learning.navigation.shield import ShieldedPolicy
from ari_twin.learning.rl.replay import ReplayBuffer
from ari_twin.learning.rl.sac import SAC, SACConfig
from ari_twin.learning.rl.spaces import box_size

TRAINING_SEED_BASE = 10**6
VALIDATION_SEED = 1
TEST_SEED = 0  # the benchmark's (results/social_nav_bench)
PUBLISHED = Path("results/checkpoints/nav_crowdnav_sac.pt")
PEER_RUNS = Path("results/social_nav_bench/runs")  # the peers on the same test episodes


@dataclass(frozen=True, kw_only=True)
class CrowdNavSACConfig:
    """Environment, agent and budget."""

    env: CrowdNavConfig = field(default_factory=CrowdNavConfig)
    """The environment: scenario, people, robot, shaping."""
    sac: SACConfig = field(default_factory=lambda: SACConfig(hidden=(256, 256)))
    """The agent (CrowdNav-size networks: 2 x 256)."""
    steps: int = 200_000
    """Environment steps (one update each after the random ones)."""
    random_steps: int = 5_000
    """Steps of uniformly random actions first."""
    eval_every: int = 20_000
    """Steps between validations."""
    validation_episodes: int = 100
    """Benchmark episodes of seed 1 per validation."""
    test_episodes: int = 500
    """Benchmark episodes of seed 0 for the final test (the peers' episodes)."""
    physics_test_episodes: int = 100
    """Of those, how many also run at the physics fidelity."""
    shield: bool = True
    """Also test the policy behind the safety shield (learning.navigation.shield)."""
    seed: int = 0
    """Seed of the agent and of its exploration."""
    warm_start: str | None = None
    """Another run's folder whose checkpoint (runs/: agent, replay, counters) this run starts from."""

    def validate(self) -> None:
        """Raise ValueError on bad counts."""
        self.sac.validate()
        check_weights(self.env.d65_weights)
        counts = ("steps", "eval_every", "validation_episodes", "test_episodes")
        if min(getattr(self, k) for k in counts) < 1 or self.random_steps < 0 or self.physics_test_episodes < 0:
            raise ValueError(f"{', '.join(counts)} must be >= 1; random_steps, physics_test_episodes >= 0")
        if self.env.fidelity != "fast":
            raise ValueError("train at the fast fidelity (env.fidelity fast); the test runs physics too")
        if self.warm_start is not None and not (Path(self.warm_start) / "runs" / "state.json").exists():
            raise ValueError(f"warm_start: {self.warm_start}/runs/state.json not found (no finished checkpoint)")


def _setting(config: CrowdNavSACConfig, seed: int, episodes: int, fidelity: str = "fast") -> BenchSetting:
    return dataclasses.replace(config.env.setting(), episodes=episodes, seed=seed, fidelity=fidelity)  # type: ignore[arg-type]


def _score(agent: SAC, config: CrowdNavSACConfig, setting: BenchSetting) -> dict:
    """The agent on a setting's episodes, behind the shield when it trains behind it (env.shield)."""
    policy: NavPolicy = LearnedNavPolicy(agent, config.env)
    return bench("sac", ShieldedPolicy(policy) if config.env.shield else policy, setting)


def train(config: CrowdNavSACConfig, out: Path) -> dict:
    """Train (or resume) and validate; returns the validation curve and the counters."""
    torch.set_num_threads(1)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    env = AriCrowdNavEnv(config.env)
    observations = box_size(env.observation_space)
    agent = SAC(observations, 2, config.sac, seed=config.seed)
    shapes = {"obs": (observations,), "action": (2,), "reward": (), "next_obs": (observations,), "done": ()}
    buffer = ReplayBuffer(config.steps, shapes)
    state: dict[str, Any] = {"step": 0, "episode": 0, "curve": [], "best": None, "wall_s": 0.0}
    if (runs / "state.json").exists():
        state = _restore(agent, buffer, runs)
    elif config.warm_start is not None:
        source = Path(config.warm_start)
        state = _restore(agent, buffer, source / "runs")
        state["warm_start"] = {"from": str(source), "step": state["step"]}
        if state["best"] is not None:  # the source's best stays the best until this run beats it
            with atomic_output(out / "policy_best.pt") as tmp:
                tmp.write_bytes((source / "policy_best.pt").read_bytes())
    rng = np.random.default_rng([config.seed, state["episode"]])  # exploration, reseeded on resume
    writer = run_writer(out, f"seed{config.seed}")
    obs, _ = env.reset(seed=TRAINING_SEED_BASE + state["episode"])
    start, losses = time.perf_counter() - state["wall_s"], {}
    checkpoint_due = False
    progress = tqdm(total=config.steps, initial=state["step"], desc="SAC crowd-nav", unit="step")
    while state["step"] < config.steps:
        state["step"] += 1
        step = state["step"]
        action = rng.uniform(-1, 1, 2) if step <= config.random_steps else agent.act(obs)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        buffer.add(obs=obs, action=action, reward=reward, next_obs=next_obs, done=float(terminated))
        obs = next_obs
        if step > config.random_steps:
            losses = agent.update(buffer.sample(config.sac.batch_size, rng))
        if step % config.eval_every == 0 or step == config.steps:
            result = _score(agent, config, _setting(config, VALIDATION_SEED, config.validation_episodes))
            point = {"step": step, "success": result["success_rate"], "collision": result["collision_rate"]}
            point["time_to_goal_s"] = result["time_to_goal_s"]
            state["curve"].append(point)
            key = (point["success"], -np.nan_to_num(point["time_to_goal_s"], nan=1e9))
            if state["best"] is None or key > tuple(state["best"]["key"]):
                state["best"] = {"key": list(key), "step": step}
                agent.save_policy(out / "policy_best.pt", {"env": dataclasses.asdict(config.env), "step": step})
            log_scalars(writer, "validation", point, step)
            log_scalars(writer, "train", {**losses, "alpha": agent.alpha}, step)
            progress.set_postfix(success=f"{point['success']:.2f}", collision=f"{point['collision']:.2f}")
            checkpoint_due = True
        if terminated or truncated:
            state["episode"] += 1
            if checkpoint_due or state["step"] >= config.steps:
                state["wall_s"] = time.perf_counter() - start
                _checkpoint(agent, buffer, state, runs)
                checkpoint_due = False
            obs, _ = env.reset(seed=TRAINING_SEED_BASE + state["episode"])
        progress.update(1)
    progress.close()
    writer.close()
    state["wall_s"] = time.perf_counter() - start
    _checkpoint(agent, buffer, state, runs)
    return state


def _restore(agent: SAC, buffer: ReplayBuffer, runs: Path) -> dict[str, Any]:
    """Load the checkpoint of `runs` into the agent and the buffer; its counters."""
    agent.load(runs / "agent.pt")
    with np.load(runs / "replay.npz") as saved:
        size = len(saved["obs"])
        buffer.load_state_dict({"arrays": dict(saved), "next": size % buffer.capacity, "size": size})
    return json.loads((runs / "state.json").read_text())


def _checkpoint(agent: SAC, buffer: ReplayBuffer, state: dict, runs: Path) -> None:
    """Agent, replay and counters, each written atomically (state.json last: it marks a complete checkpoint)."""
    agent.save(runs / "agent.pt")
    with atomic_output(runs / "replay.npz") as tmp, tmp.open("wb") as f:
        arrays: dict[str, Any] = {k: v[: buffer.size] for k, v in buffer.arrays.items()}
        np.savez(f, **arrays)
    write_json(runs / "state.json", state)


def test(config: CrowdNavSACConfig, policy: NavPolicy, name: str) -> dict:
    """A policy on the benchmark's test episodes, fast and physics."""
    fast = bench(name, policy, _setting(config, TEST_SEED, config.test_episodes))
    result = {"fast": fast}
    if config.physics_test_episodes:
        physics = bench(name, policy, _setting(config, TEST_SEED, config.physics_test_episodes, "physics"))
        same = fast["per_episode"][: config.physics_test_episodes]
        result["physics"] = physics
        result["fast_to_physics_gap"] = {
            "episodes": config.physics_test_episodes,
            "success_fast": float(np.mean([m["success"] for m in same])),
            "success_physics": physics["success_rate"],
            "outcome_agreement": float(
                np.mean([a["outcome"] == b["outcome"] for a, b in zip(same, physics["per_episode"])])
            ),
        }
    return result


def paired_with_peers(fast: dict, peers: Path) -> dict[str, dict]:
    """McNemar's exact test of success, the learned policy (`fast`, a bench result) against each peer policy
    on the same test episodes (their runs in results/social_nav_bench/runs; the learned policies' own runs
    there are left out), Holm-corrected; {} when the peers' runs are not there."""
    setting = BenchSetting(**fast["setting"])
    key = setting_key(dataclasses.replace(setting, fidelity="fast"))
    ours = np.array([m["outcome"] == "success" for m in fast["per_episode"]])
    tests = {}
    for path in sorted(peers.glob(f"*__{key}.json")):
        peer = json.loads(path.read_text())
        theirs = np.array([m["outcome"] == "success" for m in peer["per_episode"]])
        if peer["policy"] in PEERS and len(theirs) == len(ours):
            tests[f"{fast['policy']} vs {peer['policy']}"] = mcnemar(ours, theirs)
    holm_correct(tests)
    return tests


def plot(curve: list[dict], path: Path) -> None:
    """Validation success and collision rates against training steps."""
    fig, ax = new_axes(7, 4)
    steps = [p["step"] for p in curve]
    ax.plot(steps, [p["success"] for p in curve], "o-", label="success")
    ax.plot(steps, [p["collision"] for p in curve], "s--", label="collision")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("rate (validation episodes)")
    ax.set_ylim(0, 1.02)
    ax.legend()
    save_figure(fig, path)


def main() -> None:
    """Command line: train or resume, test the best policy, write the results."""
    parser = experiment_parser(__doc__, Path("results/crowdnav_sac"), CrowdNavSACConfig)
    parser.add_argument("--publish", type=boolean, default=False, help=f"copy the best policy to {PUBLISHED}")
    args, config = parse_config(parser, CrowdNavSACConfig)
    command = start_run(args.out, config)
    state = train(config, args.out)
    policy = LearnedNavPolicy.load(args.out / "policy_best.pt")
    result = test(config, policy, "sac")
    summary = {"command": command, "wall_s": state["wall_s"], "best_step": state["best"]["step"]}
    results = {
        **summary,
        "curve": state["curve"],
        "test": result,
        "paired": paired_with_peers(result["fast"], PEER_RUNS),
    }
    if config.shield:
        shielded = ShieldedPolicy(policy)
        tested = test(config, shielded, "sac+shield")
        runs = [tested[part] for part in ("fast", "physics") if part in tested]
        steps = sum(round(m["duration_s"] / STEP_S) for run in runs for m in run["per_episode"])
        results["test_shielded"] = tested
        results["paired_shielded"] = paired_with_peers(tested["fast"], PEER_RUNS)
        results["shield_interventions"] = {"commands_replaced": shielded.interventions, "steps": steps}
    write_json(args.out / "results.json", results)
    plot(state["curve"], args.out / "curve.png")
    if args.publish:
        with atomic_output(PUBLISHED) as tmp:
            tmp.write_bytes((args.out / "policy_best.pt").read_bytes())
    fast = result["fast"]
    print(
        f"test (fast): success {fast['success_rate']:.3f} collision {fast['collision_rate']:.3f} "
        f"time {fast['time_to_goal_s']:.2f} s"
    )


if __name__ == "__main__":
    main()
